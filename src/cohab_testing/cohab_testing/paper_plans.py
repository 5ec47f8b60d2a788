"""The robot's plans of the paper's section 3 in PDDL form (USAR): what the tests expect."""

COMPROMISE = [
    'move robot room1 hall1', 'move robot hall1 hall2', 'move robot hall2 hall3',
    'move robot hall3 hall4', 'move_reverse robot hall4 room4', 'move_reverse robot room4 room3',
    'pick_up_medkit robot mk2 room3', 'move robot room3 room4', 'move robot room4 hall4',
    'move_reverse robot hall4 hall3', 'conduct_triage robot hall3', 'drop_off robot mk2 hall3']
"""Section 3.1, T = 12: mk2 from room3."""

OPPORTUNISM = ['noop'] * 13 + [
    'pick_up_medkit robot mk1 room1', 'move robot room1 hall1', 'move robot hall1 hall2',
    'move robot hall2 hall3', 'conduct_triage robot hall3', 'drop_off robot mk1 hall3']
"""Section 3.2, T = 20: wait for the commander to bring mk1 to room1."""

NEGOTIATION = [
    'move robot room1 hall1', 'move robot hall1 hall2', 'move_reverse robot hall2 room2',
    'pick_up_medkit robot mk1 room2', 'move robot room2 hall2', 'move robot hall2 hall3',
    'conduct_triage robot hall3', 'move_reverse robot hall3 hall2',
    'move_reverse robot hall2 room2', 'drop_off robot mk1 room2']
"""Section 3.3, T = 12: mk1 borrowed and returned to room2 ("not use mk1 from 7 to 9")."""

PLANS: dict[str, list[str]] = {
    'compromise': COMPROMISE, 'opportunism': OPPORTUNISM, 'negotiation': NEGOTIATION}
"""The three plans by behaviour."""
