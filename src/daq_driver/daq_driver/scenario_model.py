"""The scenario of one simulated drive (``scenario`` reads it from YAML): speed profile,
road surfaces with gradual transitions (the skid pad of report §2.3.2), roughness (§1.3.2),
steering manoeuvres (§2.2), acceleration and braking (§2.3.1), bumps and the truck's yaw
and roll response. All SI."""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

from daq_driver.errors import ScenarioError

DEFAULT_SAMPLE_RATE_HZ = 400.0
DEFAULT_NORMAL_FORCE_N = 1500.0

ROUGHNESS_LEVELS_M3: dict[str, float] = {
    "smooth": 16e-6,  # ISO 8608 class A, G_d(n0) at n0 = 0.1 cycle/m
    "average": 64e-6,  # class B
    "rough": 256e-6,  # class C
}

@dataclass(frozen=True)
class Trigger:
    """When an event starts: at a time or at a distance, optionally repeating.

    ``repeat_every`` has the unit of the trigger (s or m); ``count`` is the total number of
    occurrences (``None``: unlimited).
    """

    at_time_s: float | None
    at_distance_m: float | None
    repeat_every: float | None
    count: int | None

    def occurrence(self, k: int) -> float | None:
        """Trigger value (s or m) of occurrence ``k`` (0-based), None once exhausted."""
        if self.count is not None and k >= self.count:
            return None
        base = self.at_time_s if self.at_time_s is not None else self.at_distance_m
        assert base is not None
        if k == 0:
            return base
        if self.repeat_every is None:
            return None
        return base + k * self.repeat_every


@dataclass(frozen=True)
class SpeedProfile:
    """Piecewise-linear base speed in m/s over time (constant beyond the end points)."""

    times_s: tuple[float, ...]
    speeds_mps: tuple[float, ...]


@dataclass(frozen=True)
class SurfaceSegment:
    """A stretch of road starting at ``start_m``; mu blends linearly from the previous
    segment's value over the first ``transition_m`` metres (gradual transition, §2.3.2)."""

    surface: str
    mu: float
    start_m: float
    length_m: float | None
    transition_m: float


@dataclass(frozen=True)
class LaneChange:
    """Lateral offset ``offset_m`` (signed) in ``duration_s``: a_y = 2*pi*W/T^2 sin(2*pi*t/T)."""

    trigger: Trigger
    duration_s: float
    offset_m: float


@dataclass(frozen=True)
class SpeedChange:
    """Accelerate/brake to ``to_speed_mps`` at ``rate_mps2``; after ``hold_s`` return to the
    base profile at the same rate (``hold_s`` None: the new speed is kept)."""

    trigger: Trigger
    to_speed_mps: float
    rate_mps2: float
    hold_s: float | None


@dataclass(frozen=True)
class Curve:
    """Road curve of signed radius (positive raises the wheel's slip angle and gives
    positive lateral acceleration), clothoid entry/exit of ``transition_m`` each side."""

    start_m: float
    radius_m: float
    length_m: float
    transition_m: float
    repeat_every_m: float | None
    count: int | None

    @property
    def extent_m(self) -> float:
        """Total length including both transitions."""
        return self.length_m + 2.0 * self.transition_m


@dataclass(frozen=True)
class Bump:
    """Raised-cosine bump (negative height: dip) of ``length_m`` along the road."""

    start_m: float
    height_m: float
    length_m: float
    repeat_every_m: float | None
    count: int | None


@dataclass(frozen=True)
class TruckResponse:
    """The truck body's yaw and roll response to the path (report §2.2).

    The yaw-rate gyro reads the path's yaw rate r = v kappa (the friction wheel's slip
    follows the same path) through a 2nd-order response of ``yaw_response_hz`` and
    ``yaw_response_damping``, plus white noise. The body rolls outwards by
    phi = ``roll_gradient_rad_per_mps2`` * a_y through a 2nd-order roll mode of
    ``roll_hz`` and ``roll_damping``, and the lateral accelerometer on the wheel arm, tilted
    with the body, reads g sin(phi) on top of a_y; the gyro does not. A roll gradient of 0
    (the default) leaves the accelerometer as without this model. The driver's steering
    wheel angle follows the path through a kinematic bicycle model,
    ``steering_ratio`` * atan(``wheelbase_m`` * kappa), read at the J1939 resolution.
    """

    yaw_response_hz: float = 8.0
    yaw_response_damping: float = 0.7
    gyro_noise_std_radps: float = 0.002
    roll_gradient_rad_per_mps2: float = 0.0
    roll_hz: float = 1.0
    roll_damping: float = 0.3
    wheelbase_m: float = 5.0
    steering_ratio: float = 20.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, all quantities SI."""

    name: str
    description: str
    seed: int
    sample_rate_hz: float
    normal_force_n: float
    duration_s: float | None
    route_length_m: float | None
    speed: SpeedProfile
    roughness_gd_m3: float
    surfaces: tuple[SurfaceSegment, ...]
    lane_changes: tuple[LaneChange, ...]
    speed_changes: tuple[SpeedChange, ...]
    curves: tuple[Curve, ...]
    bumps: tuple[Bump, ...]
    truck: TruckResponse = TruckResponse()

    def with_duration(self, duration_s: float) -> Scenario:
        """Same road and events, run for a fixed time instead of to the route end."""
        if not (math.isfinite(duration_s) and duration_s > 0):
            raise ScenarioError(f"duration_s: must be a positive number, got {duration_s!r}")
        return replace(self, duration_s=float(duration_s), route_length_m=None)
