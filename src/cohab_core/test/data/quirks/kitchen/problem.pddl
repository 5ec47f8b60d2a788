; The problem declares a plate twice and the toaster, a constant, again.
(define (problem kitchen-breakfast)
  (:domain kitchen)
  (:objects plate - object
            plate - object
            toaster - object)
  (:init)
  (:goal (and (made_tea) (made_toast) (taken plate))))
