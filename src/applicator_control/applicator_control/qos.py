"""QoS of the applicator topics: commands and state are reliable (brief: actuator topics)."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
"""applicator/command: every edge and heartbeat must arrive."""

STATE_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""applicator/state: a late subscriber still gets the current output."""

EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""friction/surface_event as the change detector offers it: the last decisions, latched."""

ESTIMATE_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
"""friction/estimate as the filter node offers it."""

DECISION_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""friction/decision as the change detector offers it: the newest decision, latched."""

HINT_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
"""fleet/low_friction_ahead: each hinted segment of another truck, once."""
