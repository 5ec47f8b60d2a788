"""``replay BAG``: publish the HumanAction messages of a rosbag2 bag with their recorded timing.

Reads MCAP and sqlite3 bags (rosbag2 directories as ``ros2 bag record`` writes them in Jazzy,
or a lone .mcap/.db3 file) with ``rosbags``; each message's CDR bytes are deserialized into
the real ``cohab_msgs/msg/HumanAction`` class and published through rclpy on the recorded
topic (or its ``--remap`` target) with the recorded QoS (reliable, volatile by default).
Publishing starts once every topic has a subscriber (or ``--wait`` seconds passed), so a
graph that was just started loses nothing; after the last message the process waits
``--ack-timeout`` seconds at most for the subscribers' acknowledgements, then exits.
Exit codes: 0 done (or ``--loop`` stopped by Ctrl-C), 2 bad arguments or bag, 130 interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from .bagio import HUMAN_ACTION, BagError, message_class, offered_qos, open_reader, qos_to_rclpy


@dataclass(frozen=True, slots=True)
class Timed:
    """One message to publish, ``offset`` seconds after the replay's start (rate 1)."""

    offset: float
    topic: str
    data: bytes


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Command line (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='replay', description='Replay the HumanAction messages of a rosbag2 bag (MCAP or '
        'sqlite3) onto the graph with their recorded timing.')
    parser.add_argument('bag', help='rosbag2 bag directory (or a .mcap / .db3 file)')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='playback speed factor (2 = twice as fast); default 1')
    parser.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                        help='skip the first S seconds of the bag')
    parser.add_argument('--loop', action='store_true', help='replay again and again until Ctrl-C')
    parser.add_argument('--remap', nargs='+', action='extend', default=[], metavar='FROM:=TO',
                        help='publish topic FROM of the bag on TO')
    parser.add_argument('--topics', nargs='+', action='extend', default=[], metavar='TOPIC',
                        help='replay only these HumanAction topics of the bag (default: all)')
    parser.add_argument('--wait', type=float, default=5.0, metavar='S',
                        help='wait up to S seconds for subscribers before publishing; default 5')
    parser.add_argument('--ack-timeout', type=float, default=0.5, metavar='S',
                        help='after the last message, wait up to S seconds for the subscribers '
                        "to acknowledge everything; default 0.5 (Fast DDS's acknowledgements "
                        'come with its 3 s heartbeat: delivery itself is immediate)')
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='print every published observation')
    args = parser.parse_args(argv)
    if not args.rate > 0:
        parser.error(f'--rate must be > 0, got {args.rate}')
    if args.start_offset < 0:
        parser.error(f'--start-offset must be >= 0, got {args.start_offset}')
    if args.wait < 0:
        parser.error(f'--wait must be >= 0, got {args.wait}')
    remaps = {}
    for item in args.remap:
        source, sep, target = item.partition(':=')
        if not sep or not source or not target:
            parser.error(f'--remap {item!r}: expected FROM:=TO')
        remaps[_absolute(source)] = _absolute(target)
    args.remap = remaps
    args.topics = [_absolute(t) for t in args.topics]
    return args


def split_ros_args(args: list[str]) -> tuple[list[str], list[str]]:
    """(own arguments, ROS arguments): ``--ros-args ... [--]`` blocks go to ROS.

    rclpy's ``remove_ros_args`` would also take our ``FROM:=TO`` values (the deprecated
    remapping syntax outside ``--ros-args``); only explicit blocks are ROS's here.
    """
    own: list[str] = []
    ros: list[str] = []
    inside = False
    for arg in args:
        if arg == '--ros-args':
            inside = True
            ros.append(arg)
        elif inside and arg == '--':
            inside = False
        else:
            (ros if inside else own).append(arg)
    return own, ros


def _absolute(topic: str) -> str:
    return topic if topic.startswith('/') else '/' + topic


def load(bag: str, topics: list[str]) -> tuple[list[Timed], dict[str, list]]:
    """HumanAction messages of a bag (offsets from the bag's start) and each topic's offers."""
    reader = open_reader(bag)
    try:
        actions = [c for c in reader.connections if c.msgtype == HUMAN_ACTION]
        if topics:
            missing = sorted(set(topics) - {c.topic for c in actions})
            if missing:
                raise BagError(f'{bag}: no {HUMAN_ACTION} topic {", ".join(missing)} in the bag')
            actions = [c for c in actions if c.topic in topics]
        if not actions:
            found = ', '.join(f'{c.topic} ({c.msgtype})' for c in reader.connections) or 'none'
            raise BagError(f'{bag}: no {HUMAN_ACTION} topic in the bag (topics: {found})')
        offers: dict[str, list] = {}
        for conn in actions:
            offers.setdefault(conn.topic, []).extend(offered_qos(conn))
        start = reader.start_time
        messages = [Timed((stamp - start) / 1e9, conn.topic, bytes(data))
                    for conn, stamp, data in reader.messages(connections=actions)]
    finally:
        reader.close()
    messages.sort(key=lambda m: m.offset)
    return messages, offers


MAX_HISTORY = 100_000
"""The deepest publisher history a replay keeps (messages of one topic)."""


class Replayer:
    """Publishes timed messages through one rclpy node."""

    def __init__(self, node, offers: dict[str, list], remap: dict[str, str],
                 counts: dict[str, int] | None = None) -> None:
        """Publishers for the recorded topics, with the recorded QoS.

        ``counts``: messages per topic; a publisher's history holds them all (at most
        MAX_HISTORY), so a fast replay loses none that a slow reader has not acknowledged.
        """
        from rclpy.serialization import deserialize_message

        self._node = node
        self._deserialize = deserialize_message
        self._cls = message_class(HUMAN_ACTION)
        counts = counts or {}
        self._pubs = {topic: node.create_publisher(
                          self._cls, remap.get(topic, topic),
                          qos_to_rclpy(offered, min_depth=min(MAX_HISTORY,
                                                              max(100, counts.get(topic, 0)))))
                      for topic, offered in offers.items()}
        self.stop = threading.Event()
        self.published = 0
        self.failed = 0

    def wait_for_subscribers(self, timeout: float) -> list[str]:
        """Wait until every publisher has a subscriber; return the topics that have none."""
        deadline = time.monotonic() + timeout
        while not self.stop.is_set():
            lonely = [p.topic_name for p in self._pubs.values() if p.get_subscription_count() == 0]
            if not lonely or time.monotonic() >= deadline:
                return lonely
            time.sleep(0.02)
        return []

    def play(self, messages: list[Timed], rate: float, start_offset: float,
             verbose: bool = False) -> None:
        """Publish messages at their offsets (past ``start_offset``) divided by rate."""
        todo = [m for m in messages if m.offset >= start_offset]
        if not todo:
            return
        first = todo[0].offset
        begin = time.monotonic()
        for item in todo:
            due = begin + (item.offset - first) / rate
            while not self.stop.is_set() and (left := due - time.monotonic()) > 0:
                self.stop.wait(min(left, 0.1))
            if self.stop.is_set():
                return
            try:
                msg = self._deserialize(item.data, self._cls)
            except Exception as err:  # noqa: BLE001 - rclpy raises plain exceptions on bad CDR
                self.failed += 1
                print(f'replay: skipping a malformed message on {item.topic}: {err}',
                      file=sys.stderr)
                continue
            self._pubs[item.topic].publish(msg)
            self.published += 1
            if verbose:
                label = ' '.join((msg.action, *msg.arguments))
                print(f'replay: {self._pubs[item.topic].topic_name} step {msg.step} '
                      f'{msg.agent}: ({label})', flush=True)

    def flush(self, timeout: float) -> bool:
        """Wait until the subscribers acknowledged everything published (reliable topics)."""
        from rclpy.duration import Duration

        return all(p.wait_for_all_acked(Duration(seconds=timeout)) for p in self._pubs.values())


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``replay`` executable."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    argv = sys.argv if argv is None else argv
    own, ros_args = split_ros_args(argv[1:])
    args = parse_args(own)
    try:
        messages, offers = load(args.bag, args.topics)
    except BagError as err:
        print(f'replay: {err}', file=sys.stderr)
        return 2

    rclpy.init(args=[argv[0], *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('replay')
    code = 0
    try:
        counts = Counter(m.topic for m in messages)
        player = Replayer(node, offers, args.remap, counts)
    except BagError as err:
        print(f'replay: {err}', file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
        return 2

    def interrupt(signum: int, frame: object) -> None:
        player.stop.set()

    signal.signal(signal.SIGINT, interrupt)
    signal.signal(signal.SIGTERM, interrupt)
    began = time.monotonic()
    rounds = 0
    try:
        lonely = player.wait_for_subscribers(args.wait)
        if lonely:
            print(f'replay: no subscriber on {", ".join(lonely)} after {args.wait:g} s; '
                  'publishing anyway', file=sys.stderr)
        elif not player.stop.is_set():
            time.sleep(0.1)  # let the subscribers' side of the match settle as well
        began = time.monotonic()
        while not player.stop.is_set():
            player.play(messages, args.rate, args.start_offset, args.verbose)
            rounds += 1
            if not args.loop:
                break
        if not player.stop.is_set() and args.ack_timeout > 0:
            player.flush(args.ack_timeout)
    finally:
        interrupted = player.stop.is_set()
        elapsed = time.monotonic() - began
        topics = ', '.join(sorted({args.remap.get(t, t) for t in offers}))
        loops = f', {rounds} loops' if args.loop else ''
        failed = f', {player.failed} malformed skipped' if player.failed else ''
        print(f'replayed {player.published} messages from {Path(args.bag)} on {topics} in '
              f'{elapsed:.2f} s (rate {args.rate:g}{loops}{failed})'
              f'{" - interrupted" if interrupted else ""}', flush=True)
        code = 130 if interrupted and not args.loop else 0
        node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
