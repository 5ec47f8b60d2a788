"""Fixtures of the plan executive's tests: a ROS domain and context of their own, the harness."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
import rclpy
from domain_coordinator import domain_id
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from .harness import Loop


@pytest.fixture
def ros() -> Iterator[tuple[Context, SingleThreadedExecutor]]:
    with domain_id() as domain:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        context = Context()
        rclpy.init(context=context, domain_id=domain)
        executor = SingleThreadedExecutor(context=context)
        try:
            yield context, executor
        finally:
            executor.shutdown()
            rclpy.try_shutdown(context=context)


@pytest.fixture
def loop(ros) -> Iterator[Loop]:
    harness = Loop(*ros)
    try:
        yield harness
    finally:
        harness.close()
