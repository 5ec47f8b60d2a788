; The robot of the paper's evaluation world (section 4): starts in room1 (there is no room8),
; mk1 in room2, mk2 in room3; its goal: triage in room1, ending without a medkit.
(define (problem robot)
  (:domain usar)
  (:objects
    robot - agent
    mk1 mk2 - medkit
    room1 room2 room3 room4 room5 room6 room7 hall1 hall2 hall3 hall4 hall5 - location)
  (:init
    (at robot room1)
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
    (= (total-cost) 0))
  (:goal (and (conducted_triage robot room1) (not (has_medkit robot))))
  (:metric minimize (total-cost)))
