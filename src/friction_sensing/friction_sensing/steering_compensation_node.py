"""Steering compensation node (report §2.2): removes the steering part of the force.

Subscribes to raw `friction_wheel/samples`, subtracts the scaled, delayed, low-passed
lateral acceleration from the lateral force (`SteeringStage`) and republishes the batch
on `friction_wheel/compensated`, with FLAG_UNCOMPENSATED where the correction could not
be applied. Every other field is passed on unchanged.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from friction_msgs.msg import WheelSamples
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode, unusable_count
from friction_sensing.pipeline import SteeringStage
from snowplow_runtime.node_main import run_node


class SteeringCompensationNode(PipelineStageNode):
    """friction_wheel/samples -> friction_wheel/compensated."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('steering_compensation_node', SteeringStage, **kwargs)
        self._pub = self.create_publisher(WheelSamples, 'friction_wheel/compensated',
                                          self.stream_qos)
        self.create_subscription(WheelSamples, 'friction_wheel/samples', self._on_samples,
                                 self.stream_qos)

    def _on_samples(self, msg: WheelSamples) -> None:
        flags_in = np.asarray(msg.flags, np.uint8)
        self.track(msg.first_sequence, len(msg.lateral_force), unusable_count(flags_in),
                   msg.header.stamp)
        force, flags = self.timed(lambda: self.stage.process(
            np.asarray(msg.lateral_force), np.asarray(msg.lateral_acceleration),
            np.asarray(msg.vertical_acceleration), np.asarray(msg.speed), flags_in))
        msg.lateral_force = force
        msg.flags = np.asarray(flags, np.uint8).tobytes()
        self._pub.publish(msg)


def main(args: list[str] | None = None) -> None:
    run_node(SteeringCompensationNode, 'steering_compensation_node', (ConfigError,), args)


if __name__ == '__main__':
    main()
