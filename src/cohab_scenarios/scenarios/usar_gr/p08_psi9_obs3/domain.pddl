; Urban Search And Rescue (USAR) world of Chakraborti et al., AAMAS 2016, section 2.
; Shared by the commander (human) and the robot: both agents are typed `agent`.
(define (domain usar)
  (:requirements :strips :typing :equality :negative-preconditions :action-costs)
  (:types
    locatable location - object
    agent medkit - locatable)
  (:predicates
    (at ?x - locatable ?l - location)          ; ?x is at location ?l
    (connected ?from ?to - location)           ; a door or corridor from ?from to ?to
    (has ?a - agent ?m - medkit)               ; ?a carries medkit ?m
    (has_medkit ?a - agent)                    ; ?a carries some medkit (hands full)
    (conducted_triage ?a - agent ?l - location))
  (:functions (total-cost) - number)

  ; Move along a connection.
  (:action move
    :parameters (?a - agent ?from ?to - location)
    :precondition (and (at ?a ?from) (connected ?from ?to))
    :effect (and (at ?a ?to) (not (at ?a ?from)) (increase (total-cost) 1)))

  ; Move against a connection.
  (:action move_reverse
    :parameters (?a - agent ?from ?to - location)
    :precondition (and (at ?a ?from) (connected ?to ?from))
    :effect (and (at ?a ?to) (not (at ?a ?from)) (increase (total-cost) 1)))

  (:action pick_up_medkit
    :parameters (?a - agent ?m - medkit ?l - location)
    :precondition (and (at ?a ?l) (at ?m ?l) (not (has_medkit ?a)))
    :effect (and (has ?a ?m) (has_medkit ?a) (not (at ?m ?l)) (increase (total-cost) 1)))

  (:action drop_off
    :parameters (?a - agent ?m - medkit ?l - location)
    :precondition (and (at ?a ?l) (has ?a ?m))
    :effect (and (at ?m ?l) (not (has ?a ?m)) (not (has_medkit ?a)) (increase (total-cost) 1)))

  ; Triage needs the agent on the spot with a medkit in hand.
  (:action conduct_triage
    :parameters (?a - agent ?l - location)
    :precondition (and (at ?a ?l) (has_medkit ?a))
    :effect (and (conducted_triage ?a ?l) (increase (total-cost) 1))))
