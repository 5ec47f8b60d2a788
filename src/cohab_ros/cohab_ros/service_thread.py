"""Node-side: a service whose requests are answered by a thread of its own.

A long request (a solve) must not hold the executor: the service callback is a coroutine,
in a callback group of its own, that queues the request and awaits a future which the
thread completes. No other callback of the node waits for the answer, and no second node is
needed. ``answer(request)`` makes the response in the thread. The responses have cohab's
``success`` and ``message`` fields: at most ``capacity`` requests wait, more are answered
``busy: too many {what} waiting`` at once, and an exception ``answer`` raises is the
answer's message, so every request gets an answer.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import Any

from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.task import Future


class ServiceThread:
    """A service of ``node`` answered by one thread (module docstring)."""

    def __init__(self, node: Node, srv_type: Any, name: str, *,
                 answer: Callable[[Any], Any], capacity: int, thread_name: str,
                 what: str = 'requests') -> None:
        self._node = node
        self._answer = answer
        self._busy = f'busy: too many {what} waiting'
        self._requests: queue.Queue = queue.Queue(maxsize=capacity)
        self._thread: threading.Thread | None = threading.Thread(
            target=self._serve, name=thread_name, daemon=True)
        self._thread.start()
        # A group of its own: a coroutine waiting for its answer holds its callback group, and
        # in the default one it would hold back every other callback of the node meanwhile.
        self.service = node.create_service(srv_type, name, self._on_request,
                                           callback_group=MutuallyExclusiveCallbackGroup())

    async def _on_request(self, request: Any, response: Any) -> Any:
        done = Future(executor=self._node.executor)
        done.add_done_callback(lambda _: None)  # set_result then wakes the executor
        try:
            self._requests.put_nowait((request, response, done))
        except queue.Full:
            response.success, response.message = False, self._busy
            return response
        return await done

    def _serve(self) -> None:
        while (job := self._requests.get()) is not None:
            request, response, done = job
            try:
                response = self._answer(request)
            except Exception as err:  # noqa: BLE001 - every request gets an answer
                response.success, response.message = False, f'{type(err).__name__}: {err}'
            try:
                done.set_result(response)
            except Exception:  # noqa: BLE001 - the executor is gone: nobody waits any more
                return

    def stop(self, timeout: float) -> None:
        """End the thread (after the request at hand, within ``timeout`` s) and the service."""
        if self._thread is not None:
            self._requests.put(None)
            self._thread.join(timeout=timeout)
            self._thread = None
            self._node.destroy_service(self.service)
