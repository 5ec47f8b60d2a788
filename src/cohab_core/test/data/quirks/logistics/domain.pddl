; Logistics, as in the public logistics domain: '=', negative preconditions and types
; are used, but only :strips is declared.
(define (domain logistics)
  (:requirements :strips)
  (:types truck location package - object)
  (:predicates (at ?x - object ?l - location)
               (in ?p - package ?t - truck)
               (road ?from ?to - location))

  (:action load
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?p ?l) (at ?t ?l))
    :effect (and (in ?p ?t) (not (at ?p ?l))))

  (:action unload
    :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (in ?p ?t) (at ?t ?l))
    :effect (and (at ?p ?l) (not (in ?p ?t))))

  (:action drive
    :parameters (?t - truck ?from ?to - location)
    :precondition (and (at ?t ?from) (road ?from ?to) (not (= ?from ?to))
                       (not (at ?t ?to)))
    :effect (and (at ?t ?to) (not (at ?t ?from)))))
