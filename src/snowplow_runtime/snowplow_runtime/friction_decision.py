"""The low-friction decision's three values (friction_msgs/FrictionDecision.DECISION_*) and
its rule (report §3.2), shared by the change detector that makes it and the controller that
acts on it: the one place of the rule's defaults. No rclpy."""

from enum import Enum


class FrictionDecision(Enum):
    """Unknown (settling after a start, a restart or a gap), high, or low friction."""

    UNKNOWN = 0
    HIGH = 1
    LOW = 2


MU_ON_BELOW = 0.6
"""Friction below this is low (report §3.2, "arbitrarily chosen"): the change detector's
and the controller's default."""
MU_OFF_AT = 0.65
"""Low friction clears at or above this: the hysteresis of the same rule."""


def rule_mismatch(detector: tuple[float, float], controller: tuple[float, float]) -> str:
    """Why the controller's (mu_on_below, mu_off_at) are not the rule the detector decides
    by; empty when they agree or the decision does not state its rule (0, 0)."""
    if detector == (0.0, 0.0) or \
            all(abs(a - b) <= 1e-9 for a, b in zip(detector, controller, strict=True)):
        return ''
    return (f'the change detector decides low below {detector[0]:g} and clears at '
            f'{detector[1]:g}; this controller is set to {controller[0]:g} and '
            f'{controller[1]:g}')
