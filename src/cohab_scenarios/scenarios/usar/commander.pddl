; The robot's belief about the commander (section 3): starts in room8 (one room beyond room5,
; six moves from room2), believed goal: triage in room1, ending without a medkit.
(define (problem commander)
  (:domain usar)
  (:objects
    commander - agent
    mk1 mk2 - medkit
    room1 room2 room3 room4 room5 room6 room7 room8 hall1 hall2 hall3 hall4 hall5 - location)
  (:init
    (at commander room8)
    (at mk1 room2)
    (at mk2 room3)
    (connected room1 hall1)
    (connected room2 hall2)
    (connected room3 room4)
    (connected room4 hall4)
    (connected room5 hall5)
    (connected room7 hall5)
    (connected room6 hall1)
    (connected room7 room6)
    (connected hall1 hall2)
    (connected hall2 hall3)
    (connected hall3 hall4)
    (connected hall4 hall5)
    (connected room8 room5)
    (= (total-cost) 0))
  (:goal (and (conducted_triage commander room1) (not (has_medkit commander))))
  (:metric minimize (total-cost)))
