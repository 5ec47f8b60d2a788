; The commander of the paper's evaluation world (section 4): starts in room7 (there is no room8),
; medkits mk1 in room2 and mk2 in room3. The goal line is the believed goal; the benchmark
; instances beside this file replace it by <HYPOTHESIS> (template.pddl).
(define (problem commander)
  (:domain usar)
  (:objects
    commander - agent
    mk1 mk2 - medkit
    room1 room2 room3 room4 room5 room6 room7 hall1 hall2 hall3 hall4 hall5 - location)
  (:init
    (at commander room7)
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
  (:goal (and <HYPOTHESIS>))
  (:metric minimize (total-cost)))
