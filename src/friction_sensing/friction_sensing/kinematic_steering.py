"""Path curvature from the steering wheel angle (report §2.2, the steering-angle sensor).

Kinematic bicycle model: the road wheels turn by delta = (delta_sw - offset) / ratio and
the path curvature is kappa = tan(delta) / L [1/m, REP-103: positive left, the wheel
turned counter-clockwise]; the kinematic yaw rate is r = kappa * v. No tyre slip: at the
low speeds where the compensation matters the path follows the wheels.
"""

import numpy as np


def path_curvature(steering_wheel_angle_rad: np.ndarray, steering_ratio: float,
                   wheelbase_m: float, offset_rad: float = 0.0) -> np.ndarray:
    """kappa [1/m] of a steering wheel angle [rad, counter-clockwise positive]; NaN stays
    NaN."""
    road_wheel = (np.asarray(steering_wheel_angle_rad, np.float64) - offset_rad) / steering_ratio
    return np.tan(road_wheel) / wheelbase_m
