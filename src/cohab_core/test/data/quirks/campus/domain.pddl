; A student's day on campus, as in the public bui-campus domain: one activity is
; defined twice, identically.
(define (domain campus)
  (:requirements :strips :typing)
  (:types place)
  (:constants bank library tav - place)
  (:predicates (at ?p - place) (banking) (breakfast) (studied))

  (:action move
    :parameters (?src - place ?dst - place)
    :precondition (at ?src)
    :effect (and (at ?dst) (not (at ?src))))

  (:action activity-banking
    :parameters ()
    :precondition (at bank)
    :effect (banking))

  (:action activity-breakfast
    :parameters ()
    :precondition (and (at tav))
    :effect (and (breakfast)))

  (:action activity-study
    :parameters ()
    :precondition (and (at library) (breakfast))
    :effect (studied))

  (:action activity-breakfast
    :parameters ()
    :precondition (and (at tav))   ; the same definition again
    :effect (and (breakfast))))
