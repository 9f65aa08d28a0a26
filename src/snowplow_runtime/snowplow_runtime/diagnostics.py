"""The nodes' reports on /diagnostics: statuses named '<node>: <what>', stamped arrays."""

from __future__ import annotations

from collections.abc import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

DIAGNOSTICS_TOPIC = '/diagnostics'
OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


class DiagnosticsPublisher:
    """A node's publisher on /diagnostics."""

    def __init__(self, node: Node) -> None:
        self._node = node
        self._publisher = node.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)

    def status(self, what: str, level: bytes, message: str, hardware_id: str,
               values: Mapping[str, object]) -> DiagnosticStatus:
        """One status named '<node name>: <what>'; values are shown with str()."""
        return DiagnosticStatus(
            level=level, name=f'{self._node.get_name()}: {what}', message=message,
            hardware_id=hardware_id,
            values=[KeyValue(key=key, value=str(value)) for key, value in values.items()])

    def publish(self, *statuses: DiagnosticStatus) -> None:
        """Publish the statuses as one array stamped with the node's clock."""
        array = DiagnosticArray(status=list(statuses))
        array.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(array)
