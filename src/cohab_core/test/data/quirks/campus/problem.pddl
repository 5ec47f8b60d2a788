(define (problem campus-day)
  (:domain campus)
  (:init (at bank))
  (:goal (and (banking) (studied))))
