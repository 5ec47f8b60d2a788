"""rosbag2 file helpers over ``rosbags``: a typestore knowing cohab_msgs, QoS records, writers.

Bags are rosbag2 directories (``metadata.yaml`` + one ``.mcap`` or ``.db3`` file) as
``ros2 bag record`` writes them in Jazzy (metadata version 9), or a lone ``.mcap``/``.db3``.
``offered_qos_profiles`` is what ``ros2 bag play`` reads to offer a topic with the QoS it
was recorded with: a latched (transient_local) topic recorded without it replays volatile.
Nothing here imports rclpy at module level; the QoS conversions import it when called.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cohab_core.errors import BeliefModelError, InputError
from cohab_core.textfile import read_yaml, shown
from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

if TYPE_CHECKING:
    from rclpy.qos import QoSProfile
    from rosbags.typesys.store import Typestore

HUMAN_ACTION = 'cohab_msgs/msg/HumanAction'
OBSERVATIONS_TOPIC = '/human/observations'
INFINITE = QosTime(9223372036, 854775807)
"""RMW_DURATION_INFINITE as Jazzy writes it into metadata.yaml."""


class BagError(InputError):
    """A bag that cannot be read or written, with the reason."""


@dataclass(frozen=True, slots=True)
class BagMessage:
    """One serialized message of a bag."""

    topic: str
    msgtype: str
    timestamp: int
    """Receive time in nanoseconds (rosbag2's timestamp)."""
    data: bytes


def msg_dir() -> Path:
    """Folder holding cohab_msgs' installed ``.msg`` files (share/cohab_msgs/msg)."""
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        share = Path(get_package_share_directory('cohab_msgs')) / 'msg'
    except (PackageNotFoundError, ValueError) as err:
        raise BagError(f'cohab_msgs is not installed (ament index): {err}') from None
    if not share.is_dir():
        raise BagError(f'{share}: no message definitions (is cohab_msgs built?)')
    return share


def bundled_bag(name: str = 'usar_observations') -> Path:
    """An installed bag of cohab_bringup (share/cohab_bringup/bags/NAME)."""
    from ament_index_python.packages import get_package_share_directory

    path = Path(get_package_share_directory('cohab_bringup')) / 'bags' / name
    if not path.is_dir():
        raise BagError(f'{path}: no such bundled bag')
    return path


@cache
def typestore() -> Typestore:
    """The ROS 2 Jazzy typestore with every cohab_msgs message registered from its .msg file."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for path in sorted(msg_dir().glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'cohab_msgs/msg/{path.stem}'))
    store.register(types)
    return store


def human_action_cdr(agent: str, action: str, arguments: list[str], step: int, t_ns: int,
                     frame_id: str = '') -> bytes:
    """A HumanAction stamped ``t_ns``, CDR-serialized by the typestore (as a bag stores it)."""
    store = typestore()
    header, stamp = store.types['std_msgs/msg/Header'], store.types['builtin_interfaces/msg/Time']
    msg = store.types[HUMAN_ACTION](
        header=header(stamp=stamp(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=frame_id),
        agent=agent, action=action, arguments=arguments, step=step)
    return bytes(store.serialize_cdr(msg, HUMAN_ACTION))


def message_class(msgtype: str) -> type:
    """The rclpy message class of ``pkg/msg/Name`` (imported from the generated module)."""
    parts = msgtype.split('/')
    if len(parts) != 3 or not all(parts):
        raise BagError(f'not a message type name: {msgtype!r} (expected pkg/msg/Name)')
    pkg, kind, name = parts
    try:
        return getattr(importlib.import_module(f'{pkg}.{kind}'), name)
    except (ImportError, AttributeError) as err:
        raise BagError(f'message type {msgtype} is not available: {err}') from None


# -- QoS ------------------------------------------------------------------------------------
def _time_of(duration: Any) -> QosTime:
    nanoseconds = int(duration.nanoseconds)
    if nanoseconds >= 2**63 - 1:
        return INFINITE
    return QosTime(nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000)


def qos_from_rclpy(profile: QoSProfile) -> Qos:
    """The rosbags record of an rclpy QoS profile (the enums share rmw's values)."""
    return Qos(
        QosHistory(int(profile.history)),
        int(profile.depth),
        QosReliability(int(profile.reliability)),
        QosDurability(int(profile.durability)),
        _time_of(profile.deadline),
        _time_of(profile.lifespan),
        QosLiveliness(int(profile.liveliness)),
        _time_of(profile.liveliness_lease_duration),
        bool(profile.avoid_ros_namespace_conventions),
    )


def state_qos() -> Qos:
    """Offered QoS of a cohab state topic: reliable, transient_local, keep_last 1."""
    return Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
               INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)


def event_qos(depth: int = 10) -> Qos:
    """Offered QoS of a cohab event stream (observations): reliable, volatile, keep_last 10."""
    return Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, QosDurability.VOLATILE,
               INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)


def qos_to_rclpy(offered: Iterable[Qos], min_depth: int = 10) -> QoSProfile:
    """A publisher profile replaying what the recorded publishers offered.

    As rosbag2's player: the recorded reliability and durability when all recorded offers
    agree on them (falling back to reliable / volatile otherwise or when nothing was
    recorded), keep_last with at least ``min_depth`` so a fast replay drops nothing.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    offers = list(offered)
    reliabilities = {q.reliability for q in offers}
    durabilities = {q.durability for q in offers}
    reliability = (ReliabilityPolicy.BEST_EFFORT
                   if reliabilities == {QosReliability.BEST_EFFORT}
                   else ReliabilityPolicy.RELIABLE)
    durability = (DurabilityPolicy.TRANSIENT_LOCAL
                  if durabilities == {QosDurability.TRANSIENT_LOCAL}
                  else DurabilityPolicy.VOLATILE)
    depth = max([min_depth, *(q.depth for q in offers if q.history == QosHistory.KEEP_LAST)])
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability,
                      durability=durability)


# -- reading and writing --------------------------------------------------------------------
def open_reader(path: str | os.PathLike[str]) -> Reader:
    """An open rosbags Reader of a bag directory or storage file; BagError if unreadable."""
    path = Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such bag (expected a rosbag2 directory, .mcap or .db3)')
    metadata = path / 'metadata.yaml'
    if path.is_dir() and not metadata.is_file():
        storage = sorted([*path.glob('*.mcap'), *path.glob('*.db3')])
        if len(storage) != 1:
            raise BagError(f'{path}: not a rosbag2 bag (no metadata.yaml'
                           f'{" and no single .mcap/.db3 file" if not storage else ""})')
        path = storage[0]
    elif path.is_dir():
        _check_metadata(metadata)
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, ValueError, KeyError) as err:
        raise BagError(f'{path}: cannot read bag: {shown(" ".join(str(err).split()), 300)}') \
            from None
    return reader


def _check_metadata(metadata: Path) -> None:
    """BagError in one line (file:line) unless metadata.yaml is YAML with the rosbag2 key."""
    try:
        doc = read_yaml(metadata)
    except BeliefModelError as err:
        raise BagError(f'not a rosbag2 bag: {err}') from None
    except OSError as err:
        raise BagError(f'{metadata}: cannot read: {err.strerror or err}') from None
    if not isinstance(doc, dict) or 'rosbag2_bagfile_information' not in doc:
        raise BagError(f'not a rosbag2 bag: {metadata}: no rosbag2_bagfile_information '
                       'mapping')


def read_bag(path: str | os.PathLike[str], topics: Iterable[str] = (),
             msgtype: str | None = None) -> Iterator[tuple[Connection, BagMessage]]:
    """Messages of a bag in timestamp order, optionally only some topics or one type."""
    wanted = set(topics)
    reader = open_reader(path)
    try:
        conns = [c for c in reader.connections if (not wanted or c.topic in wanted)
                 and (msgtype is None or c.msgtype == msgtype)]
        if not conns:
            return
        for conn, timestamp, data in reader.messages(connections=conns):
            yield conn, BagMessage(conn.topic, conn.msgtype, timestamp, bytes(data))
    finally:
        reader.close()


def offered_qos(connection: Connection) -> list[Qos]:
    """offered_qos_profiles recorded for a connection (empty if the bag has none)."""
    return list(getattr(connection.ext, 'offered_qos_profiles', []) or [])


def open_writer(path: str | os.PathLike[str], storage: str = 'mcap') -> Writer:
    """An open rosbag2 v9 writer (Jazzy's format) with MCAP or sqlite3 storage."""
    plugins = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
    if storage not in plugins:
        raise BagError(f'unknown storage {storage!r} (known: {", ".join(plugins)})')
    try:
        writer = Writer(Path(path), version=9, storage_plugin=plugins[storage])
        writer.open()
    except WriterError as err:
        raise BagError(str(err)) from None
    return writer


def add_connection(writer: Writer, topic: str, msgtype: str, offered: Iterable[Qos] = (),
                   rihs01: str | None = None) -> Connection:
    """Register a topic with its type definition (from ``typestore()``) and offered QoS.

    ``rihs01`` overrides the type hash rosbags computes (e.g. the one discovered on the
    graph, ``RIHS01_<hex>``).
    """
    store = typestore()
    if msgtype not in store.fielddefs:
        raise BagError(f'message type {msgtype} is unknown to the typestore (neither a Jazzy '
                       'standard type nor a cohab_msgs type)')
    msgdef, _ = store.generate_msgdef(msgtype, ros_version=2)
    return writer.add_connection(topic, msgtype, msgdef=msgdef,
                                 rihs01=rihs01 or store.hash_rihs01(msgtype),
                                 serialization_format='cdr', offered_qos_profiles=list(offered))


def rihs01_of(type_hash: object) -> str | None:
    """``RIHS01_<hex>`` of an rclpy TypeHash (None when the graph did not report one)."""
    if getattr(type_hash, 'version', 0) != 1:
        return None
    return 'RIHS01_' + bytes(type_hash.value).hex()
