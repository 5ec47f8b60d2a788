"""SignalWatch: the first SIGINT / SIGTERM is named, wakes the node and interrupts its work."""

from __future__ import annotations

import os
import signal
import threading

import pytest
import rclpy
from cohab_ros.shutdown import SignalWatch
from rclpy.node import Node

pytestmark = pytest.mark.ros


def test_the_first_signal_interrupts_work_the_executor_cannot_leave(
        context: rclpy.Context) -> None:
    interrupted = threading.Event()
    watch = SignalWatch()
    node = Node('signal_watch_probe', context=context)
    try:
        watch.attach(node, interrupted.set)
        os.kill(os.getpid(), signal.SIGTERM)
        # a callback busy in a search would wait on its stop event like this
        assert interrupted.wait(5.0), 'interrupt was not called'
        assert watch.received == 'SIGTERM'
    finally:
        watch.close()
        node.destroy_node()
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.default_int_handler if signum == signal.SIGINT
                          else signal.SIG_DFL)
        signal.set_wakeup_fd(-1)
