"""A simulated truck on the J1939 bus: CCVS1 and VDC2 frames from a speed/yaw profile.

`TruckProfile` holds speed and yaw rate against time, from a table or from a scenario's
kinematics (speed profile, lane changes and curves: r = v kappa + a_lane / v). The
steering wheel angle follows from a kinematic bicycle model,
delta_sw = ratio * atan(wheelbase * r / v), and the lateral acceleration is v r.
`FrameGenerator` encodes them with the shipped DBC at the J1939 rates (CCVS1 every 100 ms,
VDC2 every 10 ms), unused bits at 1 as J1939 requires. Pure: no bus, no clock.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import can
from cantools.database.can import Message as DbcMessage
import numpy as np

from daq_driver.j1939_decoding import PGN_CCVS1, PGN_VDC2, J1939Decoder, frame_id
from daq_driver.route_features import curve_curvature
from daq_driver.scenario import Scenario
from daq_driver.vehicle_motion import VehicleMotion

CCVS1_PERIOD_S = 0.1
VDC2_PERIOD_S = 0.01
MIN_TURNING_SPEED_MPS = 0.5
"""Below this speed the simulated truck does not yaw (no division by a zero speed)."""


@dataclass(frozen=True)
class TruckProfile:
    """Speed (m/s) and yaw rate (rad/s, positive left) at increasing times (s)."""

    times_s: np.ndarray
    speeds_mps: np.ndarray
    yaw_rates_rps: np.ndarray

    def __post_init__(self) -> None:
        if not (len(self.times_s) == len(self.speeds_mps) == len(self.yaw_rates_rps) >= 1):
            raise ValueError('times, speeds and yaw rates must be equally long and not empty')
        if np.any(np.diff(self.times_s) <= 0):
            raise ValueError('profile times must increase')

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def at(self, t_s: float) -> tuple[float, float]:
        """(speed, yaw rate) at `t_s`, linearly interpolated, held past either end."""
        return (float(np.interp(t_s, self.times_s, self.speeds_mps)),
                float(np.interp(t_s, self.times_s, self.yaw_rates_rps)))

    @classmethod
    def from_scenario(cls, scenario: Scenario, rate_hz: float = 100.0,
                      max_duration_s: float = 3600.0) -> TruckProfile:
        """The scenario's kinematics, sampled at `rate_hz` for its duration (or route)."""
        fs = scenario.sample_rate_hz
        duration = scenario.duration_s if scenario.duration_s is not None else max_duration_s
        total = int(min(duration, max_duration_s) * fs) + 1
        motion = VehicleMotion(scenario)
        speeds, positions, lateral = [], [], []
        step = int(fs)
        for first in range(0, total, step):
            batch = motion.step(first, min(step, total - first))
            speeds.append(batch.speed_mps)
            positions.append(batch.position_m)
            lateral.append(batch.lane_change_accel_mps2)
            if scenario.route_length_m is not None \
                    and batch.position_m[-1] >= scenario.route_length_m:
                break
        v, x, a = (np.concatenate(parts) for parts in (speeds, positions, lateral))
        keep = slice(None, None, max(1, round(fs / rate_hz)))
        v, x, a = v[keep], x[keep], a[keep]
        turning = v >= MIN_TURNING_SPEED_MPS
        yaw = np.where(turning, v * curve_curvature(x, scenario.curves)
                       + a / np.where(turning, v, 1.0), 0.0)
        times = np.arange(len(v)) * (keep.step / fs)
        return cls(times, v, yaw)


def steering_wheel_angle(speed_mps: float, yaw_rate_rps: float, wheelbase_m: float,
                         steering_ratio: float) -> float:
    """rad, kinematic bicycle model: ratio * atan(L r / v); 0 below the turning speed."""
    if speed_mps < MIN_TURNING_SPEED_MPS:
        return 0.0
    return steering_ratio * math.atan(wheelbase_m * yaw_rate_rps / speed_mps)


class FrameGenerator:
    """CCVS1 and VDC2 frames of a profile, in time order, as a bus would carry them."""

    def __init__(self, profile: TruckProfile, decoder: J1939Decoder,
                 wheelbase_m: float = 5.0, steering_ratio: float = 20.0) -> None:
        self.profile = profile
        self._wheelbase = wheelbase_m
        self._ratio = steering_ratio
        self._ccvs1 = decoder.dbc_message(PGN_CCVS1)
        self._vdc2 = decoder.dbc_message(PGN_VDC2)
        self._ids = {pgn: frame_id(pgn, decoder.source_addresses[pgn])
                     for pgn in (PGN_CCVS1, PGN_VDC2)}
        self._next = {PGN_CCVS1: 0, PGN_VDC2: 0}   # index of each PGN's next frame
        self._period = {PGN_CCVS1: CCVS1_PERIOD_S, PGN_VDC2: VDC2_PERIOD_S}

    @property
    def finished(self) -> bool:
        return all(self._next[p] * self._period[p] > self.profile.duration_s
                   for p in self._next)

    def frames_until(self, t_s: float) -> list[can.Message]:
        """Every frame due at or before `t_s` not returned yet (timestamps: profile time)."""
        due: list[tuple[float, int]] = []
        for pgn, period in self._period.items():
            while (t := self._next[pgn] * period) <= min(t_s, self.profile.duration_s):
                due.append((t, pgn))
                self._next[pgn] += 1
        due.sort()
        return [self.frame(pgn, t) for t, pgn in due]

    def frame(self, pgn: int, t_s: float) -> can.Message:
        """The frame of `pgn` at profile time `t_s`."""
        speed, yaw = self.profile.at(t_s)
        if pgn == PGN_CCVS1:
            data = _encode(self._ccvs1, {'WheelBasedVehicleSpeed': speed * 3.6})
        else:
            angle = steering_wheel_angle(speed, yaw, self._wheelbase, self._ratio)
            data = _encode(self._vdc2, {'SteeringWheelAngle': angle, 'YawRate': yaw,
                                        'LateralAcceleration': speed * yaw})
        return can.Message(timestamp=t_s, arbitration_id=self._ids[pgn], data=data,
                           is_extended_id=True)


def _encode(message: DbcMessage, values: dict[str, float]) -> bytes:
    """8 data bytes, each value clipped to its signal's range, unused bits at 1."""
    clipped = {name: min(max(value, message.get_signal_by_name(name).minimum),
                         message.get_signal_by_name(name).maximum)
               for name, value in values.items()}
    return message.encode(clipped, padding=True)
