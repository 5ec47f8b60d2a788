; The human of the paper's evaluation world (section 4): starts in room7, medkits mk1 in room2
; and mk2 in room3. The goal line is a believed goal for ./cohab sim; the evaluation instances
; (./cohab eval generate) replace it by each hypothesis of their Ψ.
(define (problem human)
  (:domain usar)
  (:objects
    human - agent
    mk1 mk2 - medkit
    room1 room2 room3 room4 room5 room6 room7 hall1 hall2 hall3 hall4 hall5 - location)
  (:init
    (at human room7)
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
  (:goal (and (conducted_triage human room1) (not (has_medkit human))))
  (:metric minimize (total-cost)))
