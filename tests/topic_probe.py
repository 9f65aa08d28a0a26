"""A test-side ROS participant: records topics and publishes into the graph under test.

It runs its own rclpy context and executor on a background thread, so a test can start
nodes as processes, then wait for what they publish without spinning by hand.
"""

from __future__ import annotations

from collections.abc import Callable
import threading
import time
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile


class TopicProbe:
    """Subscriptions that keep every message, and publishers, in a context of their own."""

    def __init__(self, name: str = 'topic_probe') -> None:
        self._context = Context()
        rclpy.init(context=self._context)
        self.node = rclpy.create_node(name, context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self.node)
        self._lock = threading.Lock()
        self._messages: dict[str, list[tuple[float, Any]]] = {}
        self._infos: dict[str, list[dict]] = {}
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._context.ok():
            try:
                self._executor.spin_once(timeout_sec=0.05)
            except Exception:  # the context was shut down under us
                if self._context.ok():
                    raise
                return

    def record(self, topic: str, msg_type: type, qos: QoSProfile | int = 10) -> None:
        """Keep every message on `topic`, with its arrival time (monotonic s)."""
        with self._lock:
            self._messages.setdefault(topic, [])
            self._infos.setdefault(topic, [])

        def keep(msg: Any, info: dict) -> None:
            with self._lock:
                self._messages[topic].append((time.monotonic(), msg))
                self._infos[topic].append(info)

        self.node.create_subscription(msg_type, topic, keep, qos)

    def messages(self, topic: str) -> list[Any]:
        """Messages received on `topic` so far, oldest first."""
        with self._lock:
            return [msg for _, msg in self._messages[topic]]

    def timed_messages(self, topic: str) -> list[tuple[float, Any]]:
        """(arrival time, message) pairs received on `topic` so far."""
        with self._lock:
            return list(self._messages[topic])

    def message_infos(self, topic: str) -> list[dict]:
        """The middleware's message info (timestamps, publication_sequence_number) of each
        message received on `topic`, in the order of `messages`."""
        with self._lock:
            return list(self._infos[topic])

    def publisher(self, topic: str, msg_type: type, qos: QoSProfile | int = 10):
        return self.node.create_publisher(msg_type, topic, qos)

    def wait_for(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Poll `predicate` until true or `timeout` s passed; returns its last value."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            time.sleep(0.02)
        return predicate()

    def call(self, service_type: type, service: str, request: Any,
             timeout: float = 30.0, resend_after: float = 3.0) -> Any:
        """Call `service` and return its response; for idempotent requests only.

        A server can see a request before it has matched the client's response reader,
        and the response is then lost (ros2/rmw_cyclonedds#74, ros2/rmw_fastrtps#238):
        so the request is sent again every `resend_after` s until `timeout`.
        """
        client = self.node.create_client(service_type, service)
        deadline = time.monotonic() + timeout
        assert client.wait_for_service(timeout_sec=timeout), f'{service} never appeared'
        while time.monotonic() < deadline:
            future = client.call_async(request)
            if self.wait_for(future.done, min(resend_after, deadline - time.monotonic())):
                return future.result()
            client.remove_pending_request(future)
        raise AssertionError(f'{service} did not answer within {timeout} s')

    def close(self) -> None:
        rclpy.try_shutdown(context=self._context)
        self._thread.join(timeout=5)
        self.node.destroy_node()

    def __enter__(self) -> TopicProbe:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
