"""Fixtures of the cohab_ros tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from cohab_ros.node_setup import own_context


@pytest.fixture
def context() -> Iterator[rclpy.Context]:
    """An rclpy context of the test's own (nodes made in it need no ROS graph of others)."""
    with own_context() as context:
        yield context
