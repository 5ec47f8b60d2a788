; Three blocks on the table; which tower is being built?
(define (problem blocks-3)
  (:domain blocks)
  (:objects a b c - block)
  (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c) (handempty))
  (:goal (and <HYPOTHESIS>)))
