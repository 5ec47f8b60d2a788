"""A recorded sim run is a bag of human observations like the bundled one (open-loop input)."""

from __future__ import annotations

import json
import signal
from pathlib import Path

from cohab_belief.belief import load_beliefs
from cohab_bringup.harness import free_domain, run, spawn
from cohab_core.human import Observation
from cohab_core.scenario import load_scenario
from rclpy.serialization import deserialize_message

from cohab_bringup import bagio
from cohab_msgs.msg import HumanAction


def test_record_of_a_sim_run_is_an_observation_bag(tmp_path: Path) -> None:
    """The bag holds what the world observed, and the belief takes it as the open-loop graph.

    The clock is real time, so an agent that misses a step's period does NOOP (the human is
    then not observed at that step): the bag is compared with the episode's own timeline.
    """
    out = tmp_path / 'sim_observations'
    with free_domain() as domain:
        recorder = spawn('record', 'record', str(out), '/human/observations', domain=domain)
        try:
            episode = run('sim', 'usar', '--steps', '20', '--step-period', '0.5', '--json',
                          '-p', 'observers:=2',  # the belief node and the recorder
                          domain=domain, timeout=150.0)
            assert episode.returncode == 0, episode.stdout[-3000:]
            recorder.popen.send_signal(signal.SIGINT)  # as a user stops ros2 bag record
            assert recorder.wait(30.0) == 0, recorder.output
        finally:
            recorder.stop()
    report = json.loads(episode.stdout[episode.stdout.index('{'):])
    seen = [(step['step'], a['action'], tuple(a['arguments']))
            for step in report['timeline'] for agent, a in step['actions'].items()
            if agent == 'commander' and a['succeeded'] and a['action'] != 'noop']
    assert seen, report['timeline']
    actions = [deserialize_message(m.data, HumanAction)
               for _, m in bagio.read_bag(out, msgtype=bagio.HUMAN_ACTION)]
    last = report['timeline'][-1]['step']  # the world may tick once more before it stops
    assert [(a.step, a.action, tuple(a.arguments)) for a in actions if a.step <= last] == seen
    belief = load_beliefs(load_scenario('usar'))['commander']
    for a in actions:  # what the belief node does with the bag in the open-loop graph
        assert belief.observe(Observation(a.agent, a.action, tuple(a.arguments), a.step)).accepted
    reached = 'commander' in report['summary']['goals_reached']
    assert belief.task.satisfies(belief.task.goal, belief.state) == reached, report['summary']


def test_a_recorded_sim_run_holds_the_markers(tmp_path: Path) -> None:
    """Recording /cohab/markers beside a sim run gives an MCAP Foxglove plays (README "See it")."""
    from visualization_msgs.msg import MarkerArray

    out = tmp_path / 'sim_markers'
    with free_domain() as domain:
        recorder = spawn('record', 'record', str(out), '/cohab/markers', '/world/steps',
                         domain=domain)
        try:
            episode = run('sim', 'usar', '--steps', '8', '--step-period', '0.3',
                          domain=domain, timeout=150.0)
            assert episode.returncode == 0, episode.stdout[-3000:]
            recorder.popen.send_signal(signal.SIGINT)
            assert recorder.wait(30.0) == 0, recorder.output
        finally:
            recorder.stop()
    arrays = [deserialize_message(m.data, MarkerArray)
              for _, m in bagio.read_bag(out, topics=['/cohab/markers'])]
    assert len(arrays) >= 2, recorder.output  # the scene changes as the episode runs
    last = arrays[-1]
    assert {m.header.frame_id for m in last.markers} == {'map'}
    assert {'locations', 'connections', 'agents', 'resources'} <= {m.ns for m in last.markers}
    seen = {m.ns for array in arrays for m in array.markers}
    assert {'robot_plan', 'robot_plan_steps', 'predicted_plans'} <= seen, seen
    assert any(True for _ in bagio.read_bag(out, topics=['/world/steps']))
