"""Streaming physical simulator of the friction wheel, its load cell and accelerometers.

Per sample (report chapters 1–2; the physics, item by item, in the package README and
the parameters in :class:`WheelParameters`): ISO 8608 road roughness and bumps (§1.3.2,
§2.3.2), the wheel's vertical dynamics on the tyre under the constant-pressure dashpot
(Fig. 1.4), the normal force with contact loss and the truck body's heave, the lateral
force at the 5° slip angle (eq. 1.1) with its relaxation and contact recovery, steering
(§2.2) with the truck's yaw rate and body roll (``TruckResponse``), acceleration and
braking (§2.3.1), and the sensors (Fig. 1.8 sign convention, ``VERTICAL_ACCEL_SIGN``).
Every random stream has its own generator and every filter carries its state, so
consecutive ``next_batch`` calls give exactly the signal of one big call, for any split.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
import math

import numpy as np
from scipy.signal import bilinear, butter, lfilter, lfilter_zi

from daq_driver.route_features import bump_slope, curve_curvature, surface_mu
from daq_driver.scenario_model import ROUGHNESS_LEVELS_M3, Scenario
from daq_driver.vehicle_motion import VehicleMotion
from snowplow_runtime.units import STANDARD_GRAVITY_MPS2, mph_to_mps

ISO_REFERENCE_WAVENUMBER = 0.1  # n0 of ISO 8608, cycles per metre
STEERING_ANGLE_RESOLUTION_RAD = 1.0 / 1024.0  # SPN 1807's step (SAE J1939-71)

# Fig. 1.8: the smoothed force and vertical acceleration are *inversely* correlated.
# Newton's law puts the wheel's upward acceleration in phase with the normal-force
# fluctuation, so the report's sign corresponds to the accelerometer channel reading
# positive when the wheel centre accelerates towards the road (or, equivalently, to the
# load cell's compression-negative output). The channel keeps the report's sign.
VERTICAL_ACCEL_SIGN = -1.0


@dataclass(frozen=True)
class WheelParameters:
    """Physical parameters of the friction wheel, the truck and the sensors (SI)."""

    wheel_mass_kg: float = 36.0
    tyre_stiffness_n_per_m: float = 3.2e5
    damping_ratio: float = 0.07
    relaxation_length_m: float = 0.1
    relaxation_speed_floor_mps: float = 1.0
    relaxation_block_samples: int = 40
    contact_recovery_length_m: float = 0.25
    load_cell_lag_s: float = 0.0015
    load_sensitivity: float = 0.3
    slip_angle_rad: float = math.radians(5.0)
    slip_sensitivity: float = 0.5
    wheel_lever_m: float = 4.0
    max_relative_slip_change: float = 0.9
    body_heave_velocity_std_mps: float = 0.05
    body_band_hz: tuple[float, float] = (0.2, 0.9)
    arm_inertia_mass_kg: float = 18.0
    reference_speed_mps: float = mph_to_mps(30.0)
    reference_roughness_gd_m3: float = ROUGHNESS_LEVELS_M3["average"]
    roughness_patch_length_m: float = 10.0
    roughness_patch_sigma: float = 0.45
    roughness_patch_correlation: float = 0.7
    vehicle_response_hz: float = 1.2
    vehicle_response_damping: float = 0.7
    body_sway_std_mps2: float = 0.15
    body_sway_band_hz: tuple[float, float] = (0.1, 0.8)
    accel_bandwidth_hz: float = 100.0
    accel_vibration_band_hz: tuple[float, float] = (45.0, 160.0)
    accel_vibration_std_mps2: float = 30.0
    accel_noise_std_mps2: float = 0.05
    accel_cross_axis: float = 0.03
    force_noise_std_n: float = 15.0
    # Additions for drawn worlds (world_family); the defaults leave the model as above.
    slip_saturation: float = 0.0
    """c of the saturating slip curve tanh(c r) / c of the relative slip r (0: linear)."""
    lateral_inertia_mass_kg: float = 0.0
    """Wheel-assembly mass whose inertial load m a_y reaches the load cell (mu-free)."""
    lateral_accel_bias_mps2: float = 0.0
    vertical_accel_bias_mps2: float = 0.0
    rough_patch_every_m: float = 0.0
    """Spacing of rougher patches (0: none); each ``rough_patch_length_m`` long from
    ``rough_patch_start_m`` with G_d(n0) ``rough_patch_gd_m3`` (ISO 8608 class D)."""
    rough_patch_start_m: float = 0.0
    rough_patch_length_m: float = 0.0
    rough_patch_gd_m3: float = 1024e-6

    @property
    def natural_frequency_hz(self) -> float:
        """Vertical resonance of the wheel on its tyre, sqrt(k/m) / 2 pi."""
        return math.sqrt(self.tyre_stiffness_n_per_m / self.wheel_mass_kg) / (2.0 * math.pi)


@dataclass(frozen=True)
class SimBatch:
    """One batch of simulated DAQ channels plus ground truth (``mu_true``, ``position_m``,
    ``normal_force_n``), the truck's yaw-rate gyro (rad/s, positive left, REP-103) and its
    steering wheel angle (rad, counter-clockwise positive)."""

    time_s: np.ndarray
    lateral_force_n: np.ndarray
    lateral_accel_mps2: np.ndarray
    vertical_accel_mps2: np.ndarray
    speed_mps: np.ndarray
    mu_true: np.ndarray
    position_m: np.ndarray
    normal_force_n: np.ndarray
    yaw_rate_radps: np.ndarray
    steering_wheel_angle_rad: np.ndarray

    def __len__(self) -> int:
        return len(self.time_s)

    @classmethod
    def concatenate(cls, batches: Sequence[SimBatch]) -> SimBatch:
        """Join consecutive batches into one."""
        return cls(
            **{
                f.name: np.concatenate([getattr(b, f.name) for b in batches])
                for f in fields(cls)
            }
        )


class _Filter:
    """An IIR filter that keeps its lfilter state between calls. With ``settled`` the
    first call starts in steady state for its first input (no start-up step)."""

    def __init__(
        self, b: np.ndarray, a: np.ndarray, gain: float = 1.0, *, settled: bool = False
    ) -> None:
        self._b = np.asarray(b, dtype=float) / gain
        self._a = np.asarray(a, dtype=float)
        self._zi: np.ndarray | None = None if settled else np.zeros(len(self._a) - 1)

    def differentiated(self, fs: float) -> _Filter:
        """A fresh filter giving the time derivative (backward difference) of this
        filter's output for the same input."""
        return _Filter(np.convolve(self._b, [fs, -fs]), np.append(self._a, 0.0))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self._zi is None:
            self._zi = lfilter_zi(self._b, self._a) * x[0]
        y, self._zi = lfilter(self._b, self._a, x, zi=self._zi)
        return y


def _second_order(natural_hz: float, damping: float, fs: float) -> _Filter:
    """Unit-gain 2nd-order low-pass w^2 / (s^2 + 2 zeta w s + w^2), discretised."""
    wn = 2.0 * math.pi * natural_hz
    return _Filter(*bilinear([wn * wn], [1.0, 2.0 * damping * wn, wn * wn], fs))


def _unit_variance_band(band_hz: tuple[float, float], fs: float) -> _Filter:
    """2nd-order Butterworth band-pass scaled so white unit noise comes out unit variance."""
    b, a = butter(2, band_hz, btype="bandpass", fs=fs)
    impulse = np.zeros(int(20 * fs / band_hz[0]))
    impulse[0] = 1.0
    gain = math.sqrt(float(np.sum(lfilter(b, a, impulse) ** 2)))
    return _Filter(b, a, gain)


class _RoughnessPatches:
    """Log-normal roughness amplitude fixed along the road: AR(1) values at nodes every
    ``patch_length_m``, linearly interpolated, mean one."""

    def __init__(self, params: WheelParameters, rng: np.random.Generator) -> None:
        self._rng = rng
        self._length = params.roughness_patch_length_m
        self._sigma = params.roughness_patch_sigma
        rho = params.roughness_patch_correlation
        self._b = np.array([math.sqrt(1.0 - rho * rho)])
        self._a = np.array([1.0, -rho])
        self._zi = np.array([rho * rng.standard_normal()])
        self._nodes = np.empty(0)
        self._first_node = 0  # index of self._nodes[0]; nodes behind the wheel are dropped

    def __call__(self, position_m: np.ndarray) -> np.ndarray:
        s = position_m / self._length
        cell = np.floor(s)
        first = int(cell[0])
        if first > self._first_node:
            self._nodes = self._nodes[first - self._first_node:]
            self._first_node = first
        missing = int(cell[-1]) + 2 - self._first_node - len(self._nodes)
        if missing > 0:
            new, self._zi = lfilter(self._b, self._a, self._rng.standard_normal(missing),
                                    zi=self._zi)
            self._nodes = np.concatenate((self._nodes, new))
        j = cell.astype(np.int64) - self._first_node
        frac = s - cell
        g = self._nodes[j] * (1.0 - frac) + self._nodes[j + 1] * frac
        return np.exp(self._sigma * g - 0.5 * self._sigma**2)


class _Relaxation:
    """First-order lag of the lateral force with time constant relaxation_length / v;
    the speed is sampled at the start of each absolute block of samples."""

    def __init__(self, params: WheelParameters, fs: float) -> None:
        self._params = params
        self._fs = fs
        self._alpha = 1.0
        self._last: float | None = None

    def __call__(self, target: np.ndarray, speed: np.ndarray, first_index: int) -> np.ndarray:
        p = self._params
        block = p.relaxation_block_samples
        if self._last is None:
            self._last = float(target[0])
        out = np.empty_like(target)
        pos = 0
        while pos < len(target):
            index = first_index + pos
            if index % block == 0:  # the first call starts at sample 0
                tau = p.relaxation_length_m / max(float(speed[pos]), p.relaxation_speed_floor_mps)
                self._alpha = math.exp(-1.0 / (self._fs * tau))
            stop = min(len(target), pos + block - index % block)
            a = self._alpha
            out[pos:stop], _ = lfilter([1.0 - a], [1.0, -a], target[pos:stop],
                                       zi=[a * self._last])
            self._last = float(out[stop - 1])
            pos = stop
        return out


class _ContactRecovery:
    """Lateral grip after the wheel lost contact: 1 - exp(-(x - x_loss) / L_recovery),
    x_loss being the position of the latest sample with zero normal force (§1.3.2)."""

    def __init__(self, params: WheelParameters) -> None:
        self._length = params.contact_recovery_length_m
        self._last_loss = -math.inf

    def __call__(self, normal_force: np.ndarray, position_m: np.ndarray) -> np.ndarray:
        loss_position = np.where(normal_force <= 0.0, position_m, -np.inf)
        latest = np.maximum.accumulate(np.concatenate(([self._last_loss], loss_position)))[1:]
        self._last_loss = float(latest[-1])
        return -np.expm1(-(position_m - latest) / self._length)


def _empty_batch() -> SimBatch:
    return SimBatch(*(np.empty(0) for _ in fields(SimBatch)))


class WheelSimulator:
    """Deterministic (for a seed) streaming simulation of a scenario at its sample rate."""

    _STREAMS = ("road", "body", "sway", "vibration", "force", "vertical", "lateral", "patch",
                "gyro")

    def __init__(
        self, scenario: Scenario, seed: int | None = None, params: WheelParameters | None = None
    ) -> None:
        self.scenario = scenario
        self.params = params or WheelParameters()
        self.seed = scenario.seed if seed is None else seed
        p = self.params
        fs = scenario.sample_rate_hz
        self._fs = fs
        children = np.random.SeedSequence(self.seed).spawn(len(self._STREAMS))
        self._rng = {
            name: np.random.default_rng(child)
            for name, child in zip(self._STREAMS, children, strict=True)
        }
        self._motion = VehicleMotion(scenario)
        self._patches = _RoughnessPatches(p, self._rng["patch"])
        self._relaxation = _Relaxation(p, fs)
        self._recovery = _ContactRecovery(p)

        m, k = p.wheel_mass_kg, p.tyre_stiffness_n_per_m
        c = 2.0 * p.damping_ratio * math.sqrt(k * m)
        denominator = [m, c, k]
        # road velocity -> dynamic normal force k (m s + c) / D(s); -> wheel accel k s / D(s)
        self._normal_force = _Filter(*bilinear([k * m, k * c], denominator, fs))
        self._wheel_accel = _Filter(*bilinear([k, 0.0], denominator, fs))
        # truck-body heave velocity at the arm pivot (band-limited) and its derivative
        self._body = _unit_variance_band(p.body_band_hz, fs)
        self._body_rate = self._body.differentiated(fs)
        self._dashpot_damping = c
        self._sway = _unit_variance_band(p.body_sway_band_hz, fs)
        self._vibration = _unit_variance_band(p.accel_vibration_band_hz, fs)
        tau = 1.0 / (2.0 * math.pi * p.accel_bandwidth_hz)
        self._accel_sensor = _Filter(*bilinear([1.0], [tau, 1.0], fs))
        self._load_cell = _Filter(*bilinear([1.0], [p.load_cell_lag_s, 1.0], fs), settled=True)
        self._vehicle_response = _second_order(p.vehicle_response_hz,
                                               p.vehicle_response_damping, fs)
        truck = scenario.truck
        self._yaw_response = _second_order(truck.yaw_response_hz, truck.yaw_response_damping,
                                           fs)
        self._roll = _second_order(truck.roll_hz, truck.roll_damping, fs)
        self._road_psd_per_speed = (
            4.0 * math.pi**2 * scenario.roughness_gd_m3 * ISO_REFERENCE_WAVENUMBER**2
        )
        self._index = 0
        self._finished = False
        self._total = (
            None if scenario.duration_s is None else round(scenario.duration_s * fs)
        )

    @property
    def total_samples(self) -> int | None:
        """Samples in the whole run (None for a route-length scenario: ends at the route)."""
        return self._total

    @property
    def samples_emitted(self) -> int:
        return self._index

    @property
    def finished(self) -> bool:
        return self._finished

    def _rough_patch_scale(self, position_m: np.ndarray) -> np.ndarray:
        """Road-amplitude factor sqrt(G_patch / G_d) inside the rough patches, 1 outside."""
        p = self.params
        offset = np.mod(position_m - p.rough_patch_start_m, p.rough_patch_every_m)
        inside = (position_m >= p.rough_patch_start_m) & (offset < p.rough_patch_length_m)
        ratio = math.sqrt(p.rough_patch_gd_m3 / max(self.scenario.roughness_gd_m3, 1e-12))
        return np.where(inside, ratio, 1.0)

    def _normals(self, stream: str, n: int) -> np.ndarray:
        return self._rng[stream].standard_normal(n)

    def next_batch(self, n: int) -> SimBatch:
        """The next ``n`` samples (fewer at the end of the run, empty once finished)."""
        if n < 0:
            raise ValueError(f"batch size must be >= 0, got {n}")
        if self._total is not None:
            n = min(n, self._total - self._index)
        if n == 0 or self._finished:
            return _empty_batch()
        sc, p, fs = self.scenario, self.params, self._fs
        i0 = self._index
        motion = self._motion.step(i0, n)
        v, x = motion.speed_mps, motion.position_m
        lane_accel = motion.lane_change_accel_mps2
        if sc.route_length_m is not None:
            end = int(np.searchsorted(x, sc.route_length_m, side="left"))
            if end < n:
                n, self._finished = end + 1, True
                v, x, lane_accel = v[:n], x[:n], lane_accel[:n]
        self._index += n
        if self._total is not None and self._index >= self._total:
            self._finished = True

        patches = self._patches(x)
        if p.rough_patch_every_m > 0:
            patches = patches * self._rough_patch_scale(x)
        excitation = np.sqrt(v / p.reference_speed_mps
                             * sc.roughness_gd_m3 / p.reference_roughness_gd_m3)
        road_velocity = (
            np.sqrt(self._road_psd_per_speed * v * fs / 2.0) * patches * self._normals("road", n)
            + v * bump_slope(x, sc.bumps)
        )
        wheel_accel = self._wheel_accel(road_velocity)
        body_noise = p.body_heave_velocity_std_mps * excitation * self._normals("body", n)
        body_force = -(self._dashpot_damping * self._body(body_noise)
                       + p.arm_inertia_mass_kg * self._body_rate(body_noise))
        normal_force = np.maximum(
            sc.normal_force_n + self._normal_force(road_velocity) + body_force, 0.0)
        path_curvature = curve_curvature(x, sc.curves)
        mu = surface_mu(x, sc.surfaces)
        slip_curvature = path_curvature + lane_accel / np.maximum(
            v, p.relaxation_speed_floor_mps) ** 2
        force = self._lateral_force(i0, v, x, mu, normal_force, slip_curvature,
                                    v * v * path_curvature + lane_accel)

        vibration = (p.accel_vibration_std_mps2 * excitation * patches
                     * self._vibration(self._normals("vibration", n)))
        vertical = (self._accel_sensor(VERTICAL_ACCEL_SIGN * wheel_accel) + vibration
                    + p.accel_noise_std_mps2 * self._normals("vertical", n))
        path_accel = v * v * path_curvature + lane_accel
        lateral = (
            self._vehicle_response(path_accel)
            + p.body_sway_std_mps2 * excitation * self._sway(self._normals("sway", n))
            + p.accel_cross_axis * wheel_accel
            + p.accel_noise_std_mps2 * self._normals("lateral", n)
        )
        truck = sc.truck
        if truck.roll_gradient_rad_per_mps2 > 0.0:
            roll = truck.roll_gradient_rad_per_mps2 * self._roll(path_accel)
            lateral = lateral + STANDARD_GRAVITY_MPS2 * np.sin(roll)
        if p.lateral_accel_bias_mps2 or p.vertical_accel_bias_mps2:
            lateral = lateral + p.lateral_accel_bias_mps2
            vertical = vertical + p.vertical_accel_bias_mps2
        yaw_rate = (self._yaw_response(v * slip_curvature)
                    + truck.gyro_noise_std_radps * self._normals("gyro", n))
        steering = truck.steering_ratio * np.arctan(truck.wheelbase_m * slip_curvature)
        steering = np.round(steering / STEERING_ANGLE_RESOLUTION_RAD) \
            * STEERING_ANGLE_RESOLUTION_RAD
        time = np.arange(i0, i0 + n) / fs
        return SimBatch(time, force, lateral, vertical, v, mu, x, normal_force, yaw_rate,
                        steering)

    def _lateral_force(
        self,
        first_index: int,
        v: np.ndarray,
        x: np.ndarray,
        mu: np.ndarray,
        normal_force: np.ndarray,
        slip_curvature: np.ndarray,
        lateral_accel: np.ndarray,
    ) -> np.ndarray:
        """Load-cell force: eq. 1.1 with load sensitivity, steering slip (§2.2), relaxation
        and contact recovery (§1.3.2), the arm's inertial load, load-cell lag and noise."""
        p, f0 = self.params, self.scenario.normal_force_n
        relative_slip = np.clip(p.wheel_lever_m * slip_curvature / p.slip_angle_rad,
                                -p.max_relative_slip_change, p.max_relative_slip_change)
        if p.slip_saturation > 0:
            relative_slip = np.tanh(p.slip_saturation * relative_slip) / p.slip_saturation
        # concave grip load g(r) = r (1 + eps) / (1 + eps r), r = F_N / F_N0, g(1) = 1
        ratio = normal_force / f0
        grip_load = f0 * ratio * (1.0 + p.load_sensitivity) / (1.0 + p.load_sensitivity * ratio)
        sliding = mu * grip_load * (1.0 + p.slip_sensitivity * relative_slip)
        tyre_force = np.minimum(sliding, self._relaxation(sliding, v, first_index))
        tyre_force *= self._recovery(normal_force, x)
        if p.lateral_inertia_mass_kg:
            tyre_force = tyre_force + p.lateral_inertia_mass_kg * lateral_accel
        return self._load_cell(tyre_force) + p.force_noise_std_n * self._normals("force", len(v))


def simulate(scenario: Scenario, seed: int | None = None, chunk_samples: int = 4000,
             params: WheelParameters | None = None) -> SimBatch:
    """Run a whole scenario (must have a duration or a reachable route end) into one batch."""
    sim = WheelSimulator(scenario, seed, params)
    batches = []
    while not sim.finished:
        batches.append(sim.next_batch(chunk_samples))
    return SimBatch.concatenate(batches)
