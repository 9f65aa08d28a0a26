"""Vertical force on the extra wheel from the weight on the link (report eq. 6.1)."""

POUND_FORCE_N = 4.4482216152605
"""One pound-force in newtons (exact by definition)."""

LINK_ARM_NEAR = 16.5
"""Lever arm on the wheel side of the link in eq. 6.1 (the report's units cancel)."""

LINK_ARM_FAR = 25.5
"""Lever arm on the far side of the link in eq. 6.1."""


def pound_force_to_newtons(weight_lbf: float) -> float:
    """Convert a weight in pound-force to newtons."""
    return weight_lbf * POUND_FORCE_N


def wheel_vertical_force_n(weight_n: float) -> float:
    """Vertical force R on the extra wheel for a weight W on the link, eq. 6.1.

    R = 16.5 / (16.5 + 25.5) * W.
    """
    return LINK_ARM_NEAR / (LINK_ARM_NEAR + LINK_ARM_FAR) * weight_n
