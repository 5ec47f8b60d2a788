; A kitchen, as in the public kitchen domain: constants declared twice, once with the
; same type and once as 'object' and as the narrower 'useable'.
(define (domain kitchen)
  (:requirements :strips :typing)
  (:types useable)
  (:constants
    bread cup sugar toaster - object
    cup - object
    kettle toaster - useable)
  (:predicates (taken ?o - object) (used ?o - useable) (made_tea) (made_toast))

  (:action take
    :parameters (?o - object)
    :precondition ()
    :effect (taken ?o))

  (:action use
    :parameters (?o - useable)
    :precondition (taken ?o)
    :effect (used ?o))

  (:action make_tea
    :parameters ()
    :precondition (and (used kettle) (taken cup) (taken sugar))
    :effect (made_tea))

  (:action make_toast
    :parameters ()
    :precondition (and (used toaster) (taken bread))
    :effect (made_toast)))
