"""The low-friction decision's three values (friction_msgs/FrictionDecision.DECISION_*),
shared by the change detector that makes it and the controller that acts on it. No rclpy."""

from enum import Enum


class FrictionDecision(Enum):
    """Unknown (settling after a start, a restart or a gap), high, or low friction."""

    UNKNOWN = 0
    HIGH = 1
    LOW = 2
