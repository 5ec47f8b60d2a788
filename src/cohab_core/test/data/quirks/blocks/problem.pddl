; Three blocks on the table; the objects' type is written against its dash too.
(define (problem blocks-3)
  (:domain blocks)
  (:objects a b c -block)
  (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c) (handempty))
  (:goal (and (on a b) (on b c))))
