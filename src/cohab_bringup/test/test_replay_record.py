"""replay and record as processes, against a probe node in a ROS domain of the module's own."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from cohab_bringup.harness import Probe, free_domain, run, spawn
from cohab_ros.qos import EVENT_QOS, STATE_QOS
from rclpy.serialization import deserialize_message, serialize_message

from cohab_bringup import bagio
from cohab_msgs.msg import HumanAction, PlanStep, RobotPlan

pytestmark = [pytest.mark.ros, pytest.mark.slow]

USAR_BAG = bagio.bundled_bag()


@pytest.fixture(scope='module')
def domain() -> Iterator[int]:
    with free_domain() as domain_id:
        yield domain_id


@pytest.fixture(scope='module')
def probe(domain: int) -> Iterator[Probe]:
    with Probe(domain, 'replay_record_probe') as node:
        yield node


def action_bag(path: Path, storage: str, n: int, spacing_ns: int = 100_000_000,
               topic: str = '/human/observations') -> None:
    """N HumanActions (steps 1..n) serialized by rosbags."""
    writer = bagio.open_writer(path, storage)
    try:
        conn = bagio.add_connection(writer, topic, bagio.HUMAN_ACTION, [bagio.event_qos()])
        for i in range(n):
            t = 10**18 + i * spacing_ns
            writer.write(conn, t, bagio.human_action_cdr('commander', 'move',
                                                         ['commander', f'r{i}'], i + 1, t))
    finally:
        writer.close()


def replay(probe: Probe, domain: int, bag: Path, topic: str, expect: int, *args: str,
           timeout: float = 20.0) -> tuple[list[tuple[float, HumanAction]], str]:
    """Run replay while the probe collects ``topic``; (received, replay output)."""
    box = probe.inbox(topic, HumanAction, latched=False)
    proc = spawn('replay', 'replay', str(bag), *args, domain=domain)
    try:
        probe.spin_until(lambda: not proc.alive, timeout, 'replay exit')
        probe.spin_until(lambda: len(box) >= expect, 5.0, f'{expect} messages on {topic}')
        probe.spin_for(0.2)  # nothing more should come
        assert proc.wait(5.0) == 0, proc.output
    finally:
        proc.stop()
    return list(box.items), proc.output


def test_replays_the_usar_bag_into_a_subscriber(probe: Probe, domain: int) -> None:
    got, out = replay(probe, domain, USAR_BAG, '/human/observations', 12, '--rate', '2')
    assert len(got) == 12
    assert 'replayed 12 messages' in out
    expected = [deserialize_message(m.data, HumanAction) for _, m in bagio.read_bag(USAR_BAG)]
    for (_, msg), want in zip(got, expected, strict=True):
        assert (msg.agent, msg.action, list(msg.arguments), msg.step) == \
            (want.agent, want.action, list(want.arguments), want.step)
        assert msg.header.stamp == want.header.stamp  # recorded stamps are kept
    # 0.5 s spacing at 2x: 0.25 s apart, 2.75 s in all; the margins absorb a busy machine's
    # delivery jitter (a receipt can lag its send by a few hundred ms under parallel colcon tests)
    span = got[-1][0] - got[0][0]
    assert 2.2 < span < 4.5, span


def test_replays_an_sqlite3_bag(tmp_path: Path, probe: Probe, domain: int) -> None:
    bag = tmp_path / 'db3bag'
    action_bag(bag, 'sqlite3', 5)
    assert any(p.suffix == '.db3' for p in bag.iterdir())
    got, out = replay(probe, domain, bag, '/sq/observations', 5,
                      '--remap', '/human/observations:=/sq/observations')
    assert [m.step for _, m in got] == [1, 2, 3, 4, 5]
    assert 'replayed 5 messages' in out


def test_rate_start_offset_and_topic_selection(tmp_path: Path, probe: Probe,
                                               domain: int) -> None:
    bag = tmp_path / 'bag'
    action_bag(bag, 'mcap', 5, spacing_ns=1_000_000_000)  # at 0 1 2 3 4 s
    got, _ = replay(probe, domain, bag, '/offset/obs', 2, '--start-offset', '2.5',
                    '--rate', '2', '--topics', '/human/observations',
                    '--remap', 'human/observations:=offset/obs')
    assert [m.step for _, m in got] == [4, 5]
    gap = got[1][0] - got[0][0]
    assert 0.3 < gap < 1.5, gap  # 1 s at rate 2 = 0.5 s (margins for a busy machine)


def test_loop_until_interrupted(tmp_path: Path, probe: Probe, domain: int) -> None:
    bag = tmp_path / 'bag'
    action_bag(bag, 'mcap', 2)
    box = probe.inbox('/loop/obs', HumanAction, latched=False)
    proc = spawn('replay', 'replay', str(bag), '--loop', '--rate', '5',
                 '--remap', '/human/observations:=/loop/obs', domain=domain)
    try:
        probe.spin_until(lambda: len(box) >= 6, 15.0, '6 looped messages')
        proc.popen.send_signal(signal.SIGINT)
        assert proc.wait(30.0) == 0, proc.output  # a loaded machine takes its time to tear down
    finally:
        proc.stop()
    assert [m.step for m in box.messages[:6]] == [1, 2, 1, 2, 1, 2]
    assert 'loops' in proc.output and 'replayed' in proc.output


def test_replay_errors(tmp_path: Path, domain: int) -> None:
    missing = run('replay', str(tmp_path / 'nope'), domain=domain, timeout=30)
    assert missing.returncode == 2 and 'no such bag' in missing.stdout
    bag = tmp_path / 'plans'
    writer = bagio.open_writer(bag)
    try:
        conn = bagio.add_connection(writer, '/robot/plan', 'cohab_msgs/msg/RobotPlan')
        writer.write(conn, 1, serialize_message(RobotPlan()))
    finally:
        writer.close()
    none = run('replay', str(bag), domain=domain, timeout=30)
    assert none.returncode == 2
    assert 'no cohab_msgs/msg/HumanAction topic' in none.stdout and '/robot/plan' in none.stdout
    bad = run('replay', str(USAR_BAG), '--rate', '0', domain=domain, timeout=30)
    assert bad.returncode == 2 and '--rate' in bad.stdout


def test_record_keeps_latched_topics_latched(tmp_path: Path, probe: Probe,
                                             domain: int) -> None:
    plan_pub = probe.node.create_publisher(RobotPlan, '/rec/plan', STATE_QOS)
    obs_pub = probe.node.create_publisher(HumanAction, '/rec/obs', EVENT_QOS)
    plan = RobotPlan(status='OPTIMAL', horizon=12, origin_step=4, behaviour='compromise',
                     steps=[PlanStep(index=1, action='noop', name='NOOP')])
    plan_pub.publish(plan)  # before the recorder exists: only latching brings it in
    out = tmp_path / 'recorded'
    proc = spawn('record', 'record', str(out), '/rec/plan', 'rec/obs', '--count', '4',
                 domain=domain)
    try:
        probe.spin_until(lambda: obs_pub.get_subscription_count() > 0, 15.0,
                         'recorder subscribed /rec/obs')
        proc.wait_for_line(r'recording /rec/obs', 15.0)
        for step in (1, 2, 3):
            obs_pub.publish(HumanAction(agent='commander', action='move', step=step,
                                        arguments=['commander', 'a', 'b']))
        probe.spin_until(lambda: not proc.alive, 15.0, 'record exit after --count 4')
        assert proc.wait(5.0) == 0, proc.output
    finally:
        proc.stop()
        probe.node.destroy_publisher(plan_pub)
        probe.node.destroy_publisher(obs_pub)
    assert 'recorded 4 messages' in proc.output
    meta = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == 'mcap' and meta['version'] == 9
    topics = {t['topic_metadata']['name']: t for t in meta['topics_with_message_count']}
    plan_meta, obs_meta = topics['/rec/plan'], topics['/rec/obs']
    assert plan_meta['message_count'] == 1 and obs_meta['message_count'] == 3
    assert plan_meta['topic_metadata']['type'] == 'cohab_msgs/msg/RobotPlan'
    assert [q['durability'] for q in plan_meta['topic_metadata']['offered_qos_profiles']] == \
        ['transient_local']
    assert [q['reliability'] for q in plan_meta['topic_metadata']['offered_qos_profiles']] == \
        ['reliable']
    assert [q['durability'] for q in obs_meta['topic_metadata']['offered_qos_profiles']] == \
        ['volatile']
    # The hash discovered on the graph is the one rosbags computes from the .msg files.
    assert plan_meta['topic_metadata']['type_description_hash'] == \
        bagio.typestore().hash_rihs01('cohab_msgs/msg/RobotPlan')
    (recorded,) = [m for _, m in bagio.read_bag(out, topics=['/rec/plan'])]
    back = deserialize_message(recorded.data, RobotPlan)
    assert (back.status, back.origin_step, [s.name for s in back.steps]) == \
        ('OPTIMAL', 4, ['NOOP'])
    # ...and the recorded observations replay.
    got, _ = replay(probe, domain, out, '/rec/replayed', 3,
                    '--remap', '/rec/obs:=/rec/replayed', '--rate', '5')
    assert [m.step for _, m in got] == [1, 2, 3]


def test_record_closes_the_bag_on_sigint(tmp_path: Path, probe: Probe, domain: int) -> None:
    pub = probe.node.create_publisher(HumanAction, '/int/obs', EVENT_QOS)
    out = tmp_path / 'interrupted'
    proc = spawn('record', 'record', str(out), '/int/obs', '--storage', 'sqlite3', domain=domain)
    try:
        probe.spin_until(lambda: pub.get_subscription_count() > 0, 15.0, 'recorder subscribed')
        proc.wait_for_line(r'recording /int/obs', 15.0)
        for step in (1, 2):
            pub.publish(HumanAction(agent='commander', action='move', step=step))
        probe.spin_for(0.5)
        proc.popen.send_signal(signal.SIGINT)
        assert proc.wait(10.0) == 0, proc.output
    finally:
        proc.stop()
        probe.node.destroy_publisher(pub)
    meta = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == 'sqlite3' and meta['message_count'] == 2
    assert [deserialize_message(m.data, HumanAction).step for _, m in bagio.read_bag(out)] == \
        [1, 2]
