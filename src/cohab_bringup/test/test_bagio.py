"""bagio: rosbags typestore with cohab_msgs, bag round trips against rclpy's CDR, QoS records."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from cohab_belief.belief import load_beliefs
from cohab_core.human import Observation
from cohab_core.scenario import load_scenario
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.interfaces import QosDurability, QosReliability
from ruamel.yaml import YAML

from cohab_bringup import bagio
from cohab_msgs.msg import HumanAction, ResourceProfiles, RobotPlan

SHIPPED = bagio.bundled_bag()


def write_actions(path: Path, storage: str, qos: bagio.Qos | None = None, n: int = 5) -> None:
    """A bag of n HumanActions 0.1 s apart, serialized by rosbags."""
    writer = bagio.open_writer(path, storage)
    try:
        conn = bagio.add_connection(writer, '/human/observations', bagio.HUMAN_ACTION,
                                    [qos or bagio.event_qos()])
        for i in range(n):
            t = 10**18 + i * 10**8
            writer.write(conn, t, bagio.human_action_cdr(
                'commander', 'move', ['commander', f'room{i}', f'hall{i}'], i + 1, t, 'f'))
    finally:
        writer.close()


def test_typestore_knows_every_cohab_message() -> None:
    names = {p.stem for p in bagio.msg_dir().glob('*.msg')}
    assert {'HumanAction', 'BeliefState', 'ResourceProfiles', 'RobotPlan'} <= names
    store = bagio.typestore()
    for name in names:
        assert f'cohab_msgs/msg/{name}' in store.fielddefs
    assert store.hash_rihs01(bagio.HUMAN_ACTION).startswith('RIHS01_')


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_rosbags_bytes_load_in_rclpy(tmp_path: Path, storage: str) -> None:
    bag = tmp_path / 'bag'
    write_actions(bag, storage)
    got = [(conn, m) for conn, m in bagio.read_bag(bag)]
    assert len(got) == 5
    for i, (conn, item) in enumerate(got):
        assert conn.msgtype == bagio.HUMAN_ACTION and item.topic == '/human/observations'
        msg = deserialize_message(item.data, HumanAction)
        assert (msg.agent, msg.action, list(msg.arguments), msg.step) == \
            ('commander', 'move', ['commander', f'room{i}', f'hall{i}'], i + 1)
        assert msg.header.frame_id == 'f'
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == item.timestamp


def test_rclpy_bytes_load_in_rosbags() -> None:
    plan = RobotPlan(status='OPTIMAL', horizon=16, origin_step=3, behaviour='compromise')
    plan.steps = []
    raw = serialize_message(plan)
    back = bagio.typestore().deserialize_cdr(raw, 'cohab_msgs/msg/RobotPlan')
    assert (back.status, back.horizon, back.origin_step, back.behaviour) == \
        ('OPTIMAL', 16, 3, 'compromise')
    profiles = ResourceProfiles(origin_step=7)
    assert bagio.typestore().deserialize_cdr(serialize_message(profiles),
                                             'cohab_msgs/msg/ResourceProfiles').origin_step == 7


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_latched_qos_is_recorded_as_transient_local(tmp_path: Path, storage: str) -> None:
    bag = tmp_path / 'bag'
    write_actions(bag, storage, bagio.state_qos(), n=1)
    meta = YAML(typ='safe').load((bag / 'metadata.yaml').read_text())
    info = meta['rosbag2_bagfile_information']
    assert info['version'] == 9
    offered = info['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    # Jazzy (metadata version 9): a YAML list with policy names, not a string of numbers.
    assert offered[0]['durability'] == 'transient_local'
    assert offered[0]['reliability'] == 'reliable'
    assert offered[0]['depth'] == 1
    reader = bagio.open_reader(bag)
    try:
        (conn,) = reader.connections
        (qos,) = bagio.offered_qos(conn)
    finally:
        reader.close()
    assert qos.durability == QosDurability.TRANSIENT_LOCAL
    assert bagio.qos_to_rclpy([qos]).durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_qos_from_rclpy_round_trip() -> None:
    profile = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    qos = bagio.qos_from_rclpy(profile)
    assert qos.reliability == QosReliability.RELIABLE
    assert qos.durability == QosDurability.TRANSIENT_LOCAL
    back = bagio.qos_to_rclpy([qos], min_depth=1)
    assert (back.reliability, back.durability, back.depth) == \
        (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 1)
    assert bagio.qos_to_rclpy([]).durability == DurabilityPolicy.VOLATILE


INF = {'sec': 9223372036, 'nsec': 854775807}
JAZZY_QOS = [{  # what Jazzy's recorder writes for a latched publisher (metadata version 9)
    'history': 'keep_last', 'depth': 1, 'reliability': 'reliable',
    'durability': 'transient_local', 'deadline': INF, 'lifespan': INF,
    'liveliness': 'automatic', 'liveliness_lease_duration': INF,
    'avoid_ros_namespace_conventions': False}]
HUMBLE_QOS = yaml.safe_dump([{  # Humble/Iron (version <= 8): one YAML string, enum numbers
    'history': 1, 'depth': 1, 'reliability': 1, 'durability': 1, 'deadline': INF,
    'lifespan': INF, 'liveliness': 1, 'liveliness_lease_duration': INF,
    'avoid_ros_namespace_conventions': False}], sort_keys=False)


def ros2_metadata(version: int, storage: str, file: str, offered: object) -> str:
    """metadata.yaml with the keys, order and value forms of rosbag2's C++ writer."""
    span = {'nanoseconds': 400_000_000}
    start = {'nanoseconds_since_epoch': 10**18}
    topic = {'name': '/human/observations', 'type': bagio.HUMAN_ACTION,
             'serialization_format': 'cdr', 'offered_qos_profiles': offered,
             'type_description_hash': bagio.typestore().hash_rihs01(bagio.HUMAN_ACTION)}
    info = {
        'version': version, 'storage_identifier': storage, 'duration': span,
        'starting_time': start, 'message_count': 5,
        'topics_with_message_count': [{'topic_metadata': topic, 'message_count': 5}],
        'compression_format': '', 'compression_mode': '', 'relative_file_paths': [file],
        'files': [{'path': file, 'starting_time': start, 'duration': span,
                   'message_count': 5}],
        'custom_data': None, 'ros_distro': 'jazzy' if version >= 9 else 'humble'}
    return yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)


@pytest.mark.parametrize('storage,suffix', [('mcap', 'mcap'), ('sqlite3', 'db3')])
@pytest.mark.parametrize('layout', ['jazzy', 'humble'])
def test_reads_ros2_written_metadata(tmp_path: Path, storage: str, suffix: str,
                                     layout: str) -> None:
    """Metadata of `ros2 bag record`: v9 (Jazzy: list, names) and v8 (string of numbers)."""
    bag = tmp_path / 'bag'
    write_actions(bag, storage, bagio.state_qos())  # the storage file's records agree
    version, offered = (9, JAZZY_QOS) if layout == 'jazzy' else (8, HUMBLE_QOS)
    (bag / 'metadata.yaml').write_text(ros2_metadata(version, storage, f'bag.{suffix}', offered))
    reader = bagio.open_reader(bag)
    try:
        (conn,) = reader.connections
        assert reader.message_count == 5
        qos = bagio.offered_qos(conn)
    finally:
        reader.close()
    assert [q.durability for q in qos] == [QosDurability.TRANSIENT_LOCAL]
    assert [q.reliability for q in qos] == [QosReliability.RELIABLE]
    assert len(list(bagio.read_bag(bag))) == 5


def test_read_errors(tmp_path: Path) -> None:
    with pytest.raises(bagio.BagError, match='no such bag'):
        bagio.open_reader(tmp_path / 'missing')
    (tmp_path / 'empty').mkdir()
    with pytest.raises(bagio.BagError, match='not a rosbag2 bag'):
        bagio.open_reader(tmp_path / 'empty')
    (tmp_path / 'junk.mcap').write_bytes(b'not an mcap file')
    with pytest.raises(bagio.BagError, match='cannot read'):
        bagio.open_reader(tmp_path / 'junk.mcap')
    with pytest.raises(bagio.BagError, match='unknown to the typestore'):
        writer = bagio.open_writer(tmp_path / 'w')
        try:
            bagio.add_connection(writer, '/x', 'nope_msgs/msg/Nope')
        finally:
            writer.close()


@pytest.mark.parametrize(('metadata', 'message'), [
    (b'rosbag2_bagfile_information:\n  version: [1, 2\n  garbage: {{\n',
     "metadata.yaml:3: invalid YAML: expected ',' or ']', but got ':'"),
    (b'foo: 1\n', 'metadata.yaml: no rosbag2_bagfile_information mapping'),
    (b'\xff\xfe garbage', 'metadata.yaml:1: not UTF-8 text: byte 0xff at column 1'),
], ids=['not-yaml', 'not-rosbag2', 'not-utf8'])
def test_a_garbage_metadata_file_is_one_line(tmp_path: Path, metadata: bytes,
                                             message: str) -> None:
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'metadata.yaml').write_bytes(metadata)
    (bag / 'bag_0.mcap').write_bytes(b'')
    with pytest.raises(bagio.BagError) as caught:
        bagio.open_reader(bag)
    assert '\n' not in str(caught.value)
    assert str(caught.value).startswith(f'not a rosbag2 bag: {bag}/')
    assert message in str(caught.value)


def test_shipped_usar_bag_is_the_commanders_optimal_plan() -> None:
    items = [deserialize_message(m.data, HumanAction)
             for _, m in bagio.read_bag(SHIPPED, msgtype=bagio.HUMAN_ACTION)]
    stamps = [m.timestamp for _, m in bagio.read_bag(SHIPPED)]
    assert [m.step for m in items] == list(range(1, 13))
    assert {m.agent for m in items} == {'commander'}
    assert {b - a for a, b in zip(stamps, stamps[1:], strict=False)} == {500_000_000}
    belief = load_beliefs(load_scenario('usar'))['commander']
    for msg in items:
        assert belief.observe(Observation(msg.agent, msg.action, tuple(msg.arguments),
                                          msg.step)).accepted
    assert belief.task.satisfies(belief.task.goal, belief.state)
    labels = [(m.action, tuple(m.arguments)) for m in items]
    assert labels[6] == ('pick_up_medkit', ('commander', 'mk1', 'room2'))  # mk1 held 7..12
    assert labels[11] == ('drop_off', ('commander', 'mk1', 'room1'))
