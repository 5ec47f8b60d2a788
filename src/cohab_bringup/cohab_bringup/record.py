"""``record OUT_BAG TOPIC...``: record topics of the running graph into a rosbag2 MCAP bag.

Each topic is subscribed once its publishers are discovered, with a QoS adapted to what they
offer (as rosbag2's recorder: reliable if all are, transient_local if all are, so latched
state topics deliver their current sample), as a ``raw`` subscription whose CDR bytes go
straight into the bag. The publishers' QoS profiles are stored as ``offered_qos_profiles``
(Jazzy's metadata version 9), so ``ros2 bag play`` offers latched topics as latched again.
Stops on SIGINT/SIGTERM, after ``--duration`` seconds or ``--count`` messages, and always
closes the bag (metadata.yaml is written on close). Exit codes: 0 recorded, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from pathlib import Path

from .bagio import (
    BagError,
    add_connection,
    message_class,
    open_writer,
    qos_from_rclpy,
    rihs01_of,
)
from .replay import split_ros_args


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='record', description='Record topics of the running graph to a rosbag2 bag.')
    parser.add_argument('bag', metavar='OUT_BAG', help='bag directory to create (must not exist)')
    parser.add_argument('topics', nargs='+', metavar='TOPIC', help='topics to record')
    parser.add_argument('--duration', type=float, default=0.0, metavar='S',
                        help='stop after S seconds (default: until Ctrl-C)')
    parser.add_argument('--count', type=int, default=0, metavar='N',
                        help='stop after N messages in total (default: until Ctrl-C)')
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                        help='storage plugin; default mcap (Jazzy default)')
    args = parser.parse_args(argv)
    if args.duration < 0 or args.count < 0:
        parser.error('--duration and --count must be >= 0')
    if Path(args.bag).exists():
        parser.error(f'{args.bag} exists already, not overwriting')
    return args


def subscription_qos(infos: list):
    """QoS requested from a topic's publishers, adapted like rosbag2's recorder."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(100, len(infos)),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder:
    """Subscribes topics as their publishers appear and writes what arrives."""

    def __init__(self, node, writer, topics: list[str]) -> None:
        self._node = node
        self._writer = writer
        self._lock = threading.Lock()
        self._pending = [node.resolve_topic_name(t) for t in topics]
        self._subs: dict[str, object] = {}
        self.counts: dict[str, int] = {t: 0 for t in self._pending}
        self.total = 0
        self.errors: list[str] = []

    @property
    def pending(self) -> list[str]:
        """Topics whose publishers were not discovered yet."""
        return list(self._pending)

    def discover(self) -> None:
        """Subscribe every pending topic that has publishers now."""
        for topic in list(self._pending):
            infos = self._node.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            types = sorted({i.topic_type for i in infos})
            self._pending.remove(topic)
            if len(types) != 1:
                self.errors.append(f'{topic}: publishers disagree on the type ({types})')
                continue
            try:
                cls = message_class(types[0])
                with self._lock:
                    conn = add_connection(self._writer, topic, types[0],
                                          [qos_from_rclpy(i.qos_profile) for i in infos],
                                          rihs01_of(infos[0].topic_type_hash))
            except BagError as err:
                self.errors.append(f'{topic}: {err}')
                continue
            qos = subscription_qos(infos)
            self._subs[topic] = self._node.create_subscription(
                cls, topic, lambda data, c=conn: self._write(c, data), qos, raw=True)
            self._node.get_logger().info(
                f'recording {topic} ({types[0]}, {len(infos)} publisher(s), '
                f'{qos.durability.name.lower()})')

    def _write(self, conn, data: bytes) -> None:
        with self._lock:
            if self._writer is None:
                return
            self._writer.write(conn, time.time_ns(), data)
            self.counts[conn.topic] += 1
            self.total += 1

    def close(self) -> None:
        """Close the bag; later messages are dropped."""
        with self._lock:
            writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``record`` executable."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    argv = sys.argv if argv is None else argv
    own, ros_args = split_ros_args(argv[1:])
    args = parse_args(own)
    try:
        writer = open_writer(args.bag, args.storage)
    except BagError as err:
        print(f'record: {err}', file=sys.stderr)
        return 2

    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda signum, frame: stop.set())
    signal.signal(signal.SIGTERM, lambda signum, frame: stop.set())
    rclpy.init(args=[argv[0], *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('record')
    recorder = Recorder(node, writer, args.topics)
    began = time.monotonic()
    warned = False
    try:
        while not stop.is_set():
            if recorder.pending:
                recorder.discover()
                if recorder.pending and not warned and time.monotonic() - began > 5.0:
                    node.get_logger().warning(
                        f'no publishers yet on {", ".join(recorder.pending)}; still waiting')
                    warned = True
            rclpy.spin_once(node, timeout_sec=0.05)
            if args.count and recorder.total >= args.count:
                break
            if args.duration and time.monotonic() - began >= args.duration:
                break
    finally:
        recorder.close()
        node.destroy_node()
        rclpy.try_shutdown()
    for err in recorder.errors:
        print(f'record: {err}', file=sys.stderr)
    per_topic = ', '.join(f'{t}: {n}' for t, n in recorder.counts.items())
    print(f'recorded {recorder.total} messages to {args.bag} ({per_topic})', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
