"""The belief node's log lines about one observation, and its summary line (tally)."""

from cohab_belief.belief import (
    AHEAD,
    CONFLICT,
    DUPLICATE,
    ObservationResult,
    Rejection,
    load_beliefs,
)
from cohab_belief.tally import COUNTED, ERROR, INFO, WARNING, report, summary
from cohab_core.human import Observation
from cohab_core.scenario import load_scenario

MOVE = Observation('commander', 'move', ('commander', 'room8', 'room5'), 3)


def test_each_outcome_has_its_line_and_severity() -> None:
    assert report(MOVE, ObservationResult('accepted', step=3)) == []
    assert report(MOVE, ObservationResult(AHEAD, 'too far', 3)) == [
        (ERROR, 'step 3 of HumanAction (move commander room8 room5) rejected: too far')]
    assert report(MOVE, ObservationResult(DUPLICATE, 'seen', 3)) == [
        (INFO, 'step 3 (move commander room8 room5): seen, ignored')]
    assert report(MOVE, ObservationResult(CONFLICT, 'step held', 3)) == [
        (WARNING, 'step 3 (move commander room8 room5) rejected: conflict: step held')]


def test_the_others_it_moved_are_reported_too() -> None:
    later = Observation('commander', 'move', ('commander', 'room5', 'hall5'), 4)
    result = ObservationResult('accepted', step=3, applied=(later,), withdrawn=(later,),
                               dropped=(Rejection(later, 'out of the window'),))
    assert report(MOVE, result) == [
        (INFO, 'step 4 (move commander room5 hall5) applied: step 3 (move commander room8 '
               'room5) came before it'),
        (WARNING, 'step 4 (move commander room5 hall5) withdrawn, pending: not applicable '
                  'after step 3 (move commander room8 room5)'),
        (WARNING, 'step 4 (move commander room5 hall5) rejected: out of the window')]


def test_the_summary_counts_everything() -> None:
    belief = load_beliefs(load_scenario('usar'))['commander']
    counts = dict.fromkeys(COUNTED, 0) | {'received': 5, DUPLICATE: 1, 'malformed': 2}
    line = summary(counts, belief)
    assert line.startswith('5 received, 0 accepted in the belief (step 0), 0 pending, '
                           '1 duplicates, 0 of other humans; not applied: 2 (2 malformed, ')
