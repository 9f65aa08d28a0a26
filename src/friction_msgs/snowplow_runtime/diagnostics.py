"""One diagnostic_msgs/DiagnosticStatus per node on /diagnostics (REP-107 style)."""

from __future__ import annotations

from collections.abc import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.publisher import Publisher

DIAGNOSTICS_TOPIC = '/diagnostics'
OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)


class DiagnosticsReporter:
    """Publishes the node's status, named '<node name>: <what>', stamped with its clock."""

    def __init__(self, node: Node, what: str) -> None:
        self._node = node
        self._name = f'{node.get_name()}: {what}'
        self._publisher: Publisher = node.create_publisher(
            DiagnosticArray, DIAGNOSTICS_TOPIC, 10)

    def publish(self, level: bytes, message: str, hardware_id: str,
                values: Mapping[str, object]) -> DiagnosticStatus:
        """Publish one status; values are shown with str()."""
        status = DiagnosticStatus(
            level=level, name=self._name, message=message, hardware_id=hardware_id,
            values=[KeyValue(key=key, value=str(value)) for key, value in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(array)
        return status
