"""YAML scenario schema and loader for the friction-wheel simulator (the model:
``scenario_model``).

A scenario describes one drive: how long (``duration_s``) or how far (``route_length_m``),
the speed profile, the road surfaces by distance with gradual transitions (skid pad of
§2.3.2), the road roughness level (§1.3.2), steering manoeuvres (§2.2), acceleration and
braking (§2.3.1), bumps and the truck's yaw and roll response (``truck``,
``scenario_model.TruckResponse``). Speeds may be written in mph (``speed_unit: mph``); they are
converted to m/s here, everything after loading is SI.

Example::

    name: skid_pad_30mph
    seed: 30
    route_length_m: 500
    speed_unit: mph
    speed: {constant: 30}
    roughness: average            # smooth | average | rough | G_d(n0) in m^3
    surfaces:
      - {surface: dry_asphalt, length_m: 330}
      - {surface: wet_asphalt_soft_ice_mix, length_m: 50, transition_m: 15}
      - {surface: ice, transition_m: 15}
    manoeuvres:
      - {type: lane_change, at_time_s: 5, duration_s: 4, offset_m: 3.6}
      - {type: curve, at_distance_m: 900, radius_m: 250, length_m: 120, transition_m: 40}
      - {type: speed_change, at_distance_m: 200, to_speed: 15, rate_mps2: 1.5, hold_s: 5}
    bumps:
      - {at_distance_m: 430, height_m: 0.02, length_m: 0.4}
    truck:                        # optional, scenario_model.TruckResponse
      roll_gradient_rad_per_mps2: 0.009   # ~5 deg of body roll per g
      roll_hz: 1.0

Any event may repeat: ``repeat_every_s`` / ``repeat_every_m`` (same kind as its trigger)
and optionally ``repeat_count`` (total occurrences; unlimited when omitted), which is how
a 10-minute drive is run for an hour.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
import math
from pathlib import Path
from typing import Any

import yaml

from daq_driver.errors import ScenarioError
from daq_driver.scenario_model import (
    DEFAULT_NORMAL_FORCE_N,
    DEFAULT_SAMPLE_RATE_HZ,
    ROUGHNESS_LEVELS_M3,
    Bump,
    Curve,
    LaneChange,
    Scenario,
    SpeedChange,
    SpeedProfile,
    SurfaceSegment,
    Trigger,
    TruckResponse,
)
from daq_driver.surfaces import SURFACE_FRICTION
from snowplow_runtime.units import mph_to_mps

_SPEED_FACTORS = {"mps": 1.0, "mph": mph_to_mps(1.0)}


class _Fields:
    """Reads one mapping of a scenario, naming the path of any bad field in errors."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, Mapping):
            raise ScenarioError(f"{path}: expected a mapping, got {type(data).__name__}")
        self._data = data
        self._path = path
        self._used: set[str] = set()

    @property
    def path(self) -> str:
        return self._path or "scenario"

    def where(self, key: str) -> str:
        return f"{self._path}.{key}" if self._path else key

    def has(self, key: str) -> bool:
        return key in self._data

    def raw(self, key: str) -> Any:
        self._used.add(key)
        return self._data[key]

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        minimum: float | None = None,
        positive: bool = False,
        nonzero: bool = False,
    ) -> float:
        if key not in self._data:
            if default is None:
                raise ScenarioError(f"{self.where(key)}: required field is missing")
            return default
        value = self.raw(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{self.where(key)}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ScenarioError(f"{self.where(key)}: must be finite, got {value!r}")
        if positive and value <= 0:
            raise ScenarioError(f"{self.where(key)}: must be > 0, got {value!r}")
        if minimum is not None and value < minimum:
            raise ScenarioError(f"{self.where(key)}: must be >= {minimum}, got {value!r}")
        if nonzero and value == 0:
            raise ScenarioError(f"{self.where(key)}: must not be zero")
        return value

    def optional_number(self, key: str, **limits: Any) -> float | None:
        return self.number(key, **limits) if key in self._data else None

    def count(self, key: str) -> int | None:
        if key not in self._data:
            return None
        value = self.raw(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ScenarioError(f"{self.where(key)}: expected an integer >= 1, got {value!r}")
        return value

    def text(self, key: str, default: str) -> str:
        if key not in self._data:
            return default
        value = self.raw(key)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.where(key)}: expected text, got {value!r}")
        return value

    def items(self, key: str) -> list[Any]:
        if key not in self._data:
            return []
        value = self.raw(key)
        if not isinstance(value, list):
            raise ScenarioError(f"{self.where(key)}: expected a list")
        return value

    def finish(self) -> None:
        unknown = sorted(str(k) for k in self._data if k not in self._used)
        if unknown:
            raise ScenarioError(f"{self.path}: unknown field(s) {unknown}")


def _trigger(fields: _Fields) -> Trigger:
    at_time = fields.optional_number("at_time_s", minimum=0.0)
    at_distance = fields.optional_number("at_distance_m", minimum=0.0)
    if (at_time is None) == (at_distance is None):
        raise ScenarioError(f"{fields.path}: give exactly one of at_time_s, at_distance_m")
    every_key = "repeat_every_s" if at_time is not None else "repeat_every_m"
    wrong_key = "repeat_every_m" if at_time is not None else "repeat_every_s"
    if fields.has(wrong_key):
        raise ScenarioError(f"{fields.where(wrong_key)}: use {every_key} with this trigger")
    every = fields.optional_number(every_key, positive=True)
    count = fields.count("repeat_count")
    if count is not None and count > 1 and every is None:
        raise ScenarioError(f"{fields.where('repeat_count')}: needs {every_key}")
    if every is None:
        count = 1
    return Trigger(at_time, at_distance, every, count)


def _speed_profile(fields: _Fields, factor: float) -> SpeedProfile:
    speed = _Fields(fields.raw("speed") if fields.has("speed") else None, "speed")
    if speed.has("constant") == speed.has("points"):
        raise ScenarioError("speed: give exactly one of 'constant' or 'points'")
    if speed.has("constant"):
        value = speed.number("constant", minimum=0.0) * factor
        speed.finish()
        return SpeedProfile((0.0,), (value,))
    points = speed.items("points")
    if not points:
        raise ScenarioError("speed.points: needs at least one [time_s, speed] pair")
    times: list[float] = []
    speeds: list[float] = []
    for i, point in enumerate(points):
        where = f"speed.points[{i}]"
        if not (isinstance(point, Sequence) and len(point) == 2):
            raise ScenarioError(f"{where}: expected [time_s, speed]")
        pair = _Fields({"time_s": point[0], "speed": point[1]}, where)
        t = pair.number("time_s", minimum=0.0)
        if times and t <= times[-1]:
            raise ScenarioError(f"{where}: times must increase strictly")
        times.append(t)
        speeds.append(pair.number("speed", minimum=0.0) * factor)
    speed.finish()
    return SpeedProfile(tuple(times), tuple(speeds))


def _roughness(fields: _Fields) -> float:
    if not fields.has("roughness"):
        return ROUGHNESS_LEVELS_M3["average"]
    value = fields.raw("roughness")
    if isinstance(value, str):
        if value not in ROUGHNESS_LEVELS_M3:
            raise ScenarioError(
                f"roughness: unknown level {value!r}, use one of {sorted(ROUGHNESS_LEVELS_M3)}"
                " or G_d(n0) in m^3"
            )
        return ROUGHNESS_LEVELS_M3[value]
    return _Fields({"roughness": value}, "").number("roughness", minimum=0.0)


def _surfaces(fields: _Fields) -> tuple[SurfaceSegment, ...]:
    items = fields.items("surfaces")
    if not items:
        raise ScenarioError("surfaces: needs at least one segment")
    segments: list[SurfaceSegment] = []
    start = 0.0
    for i, item in enumerate(items):
        seg = _Fields(item, f"surfaces[{i}]")
        name = seg.text("surface", "")
        if not name:
            raise ScenarioError(f"{seg.where('surface')}: required field is missing")
        if seg.has("mu"):
            mu = seg.number("mu", minimum=0.0)
        elif name in SURFACE_FRICTION:
            mu = SURFACE_FRICTION[name]
        else:
            raise ScenarioError(
                f"{seg.where('surface')}: unknown surface {name!r}; known: "
                f"{sorted(SURFACE_FRICTION)} (or give mu)"
            )
        last = i == len(items) - 1
        length = seg.optional_number("length_m", positive=True)
        if length is None and not last:
            raise ScenarioError(f"{seg.where('length_m')}: required except on the last segment")
        transition = seg.number("transition_m", 0.0, minimum=0.0) if i else 0.0
        if i == 0 and seg.has("transition_m"):
            raise ScenarioError(f"{seg.where('transition_m')}: the first segment has none")
        if length is not None and transition > length:
            raise ScenarioError(f"{seg.where('transition_m')}: longer than the segment")
        seg.finish()
        segments.append(SurfaceSegment(name, mu, start, length, transition))
        start += length or 0.0
    return tuple(segments)


def _lane_change(ev: _Fields) -> LaneChange:
    return LaneChange(
        _trigger(ev), ev.number("duration_s", positive=True), ev.number("offset_m", nonzero=True)
    )


def _speed_change(ev: _Fields, factor: float) -> SpeedChange:
    trigger = _trigger(ev)
    to_speed = ev.number("to_speed", minimum=0.0) * factor
    rate = ev.number("rate_mps2", positive=True)
    hold = ev.optional_number("hold_s", minimum=0.0)
    if hold is None and trigger.count != 1:
        raise ScenarioError(f"{ev.where('hold_s')}: a repeating speed change needs hold_s")
    return SpeedChange(trigger, to_speed, rate, hold)


def _repeat_in_metres(ev: _Fields, extent_m: float) -> tuple[float | None, int | None]:
    every = ev.optional_number("repeat_every_m", positive=True)
    count = ev.count("repeat_count")
    if every is None:
        if count not in (None, 1):
            raise ScenarioError(f"{ev.where('repeat_count')}: needs repeat_every_m")
        return None, 1
    if every <= extent_m:
        raise ScenarioError(f"{ev.where('repeat_every_m')}: must exceed the event length")
    return every, count


def _curve(ev: _Fields) -> Curve:
    if ev.has("at_time_s"):
        raise ScenarioError(f"{ev.where('at_time_s')}: curves are placed by at_distance_m")
    start = ev.number("at_distance_m", minimum=0.0)
    radius = ev.number("radius_m", nonzero=True)
    if abs(radius) < 10.0:
        raise ScenarioError(f"{ev.where('radius_m')}: |radius| must be >= 10 m")
    length = ev.number("length_m", minimum=0.0)
    transition = ev.number("transition_m", 0.0, minimum=0.0)
    if length + transition == 0:
        raise ScenarioError(f"{ev.where('length_m')}: the curve has zero length")
    every, count = _repeat_in_metres(ev, length + 2.0 * transition)
    return Curve(start, radius, length, transition, every, count)


def _bump(ev: _Fields) -> Bump:
    start = ev.number("at_distance_m", minimum=0.0)
    height = ev.number("height_m", nonzero=True)
    length = ev.number("length_m", positive=True)
    every, count = _repeat_in_metres(ev, length)
    return Bump(start, height, length, every, count)


def _truck(fields: _Fields) -> TruckResponse:
    if not fields.has("truck"):
        return TruckResponse()
    truck = _Fields(fields.raw("truck"), "truck")
    default = TruckResponse()
    response = TruckResponse(
        yaw_response_hz=truck.number("yaw_response_hz", default.yaw_response_hz,
                                     positive=True),
        yaw_response_damping=truck.number("yaw_response_damping",
                                          default.yaw_response_damping, positive=True),
        gyro_noise_std_radps=truck.number("gyro_noise_std_radps",
                                          default.gyro_noise_std_radps, minimum=0.0),
        roll_gradient_rad_per_mps2=truck.number(
            "roll_gradient_rad_per_mps2", default.roll_gradient_rad_per_mps2, minimum=0.0),
        roll_hz=truck.number("roll_hz", default.roll_hz, positive=True),
        roll_damping=truck.number("roll_damping", default.roll_damping, positive=True),
        wheelbase_m=truck.number("wheelbase_m", default.wheelbase_m, positive=True),
        steering_ratio=truck.number("steering_ratio", default.steering_ratio, positive=True),
    )
    truck.finish()
    return response


def parse_scenario(data: Any, *, default_name: str = "scenario") -> Scenario:
    """Validate a scenario mapping (as loaded from YAML) into a :class:`Scenario`."""
    fields = _Fields(data, "")
    name = fields.text("name", default_name)
    description = fields.text("description", "")
    seed_value = fields.raw("seed") if fields.has("seed") else 0
    if isinstance(seed_value, bool) or not isinstance(seed_value, int) or seed_value < 0:
        raise ScenarioError(f"seed: expected a non-negative integer, got {seed_value!r}")
    rate = fields.number("sample_rate_hz", DEFAULT_SAMPLE_RATE_HZ, positive=True)
    normal_force = fields.number("normal_force_n", DEFAULT_NORMAL_FORCE_N, positive=True)
    duration = fields.optional_number("duration_s", positive=True)
    route = fields.optional_number("route_length_m", positive=True)
    if (duration is None) == (route is None):
        raise ScenarioError("give exactly one of duration_s, route_length_m")
    unit = fields.text("speed_unit", "mps")
    if unit not in _SPEED_FACTORS:
        raise ScenarioError(f"speed_unit: expected one of {sorted(_SPEED_FACTORS)}, got {unit!r}")
    factor = _SPEED_FACTORS[unit]
    speed = _speed_profile(fields, factor)
    roughness = _roughness(fields)
    surfaces = _surfaces(fields)

    lane_changes: list[LaneChange] = []
    speed_changes: list[SpeedChange] = []
    curves: list[Curve] = []
    for i, item in enumerate(fields.items("manoeuvres")):
        ev = _Fields(item, f"manoeuvres[{i}]")
        kind = ev.text("type", "")
        if kind == "lane_change":
            lane_changes.append(_lane_change(ev))
        elif kind == "speed_change":
            speed_changes.append(_speed_change(ev, factor))
        elif kind == "curve":
            curves.append(_curve(ev))
        else:
            raise ScenarioError(
                f"{ev.where('type')}: expected lane_change, curve or speed_change, got {kind!r}"
            )
        ev.finish()
    bumps: list[Bump] = []
    for i, item in enumerate(fields.items("bumps")):
        ev = _Fields(item, f"bumps[{i}]")
        bumps.append(_bump(ev))
        ev.finish()
    truck = _truck(fields)
    fields.finish()

    if route is not None:
        if speed.speeds_mps[-1] <= 0:
            raise ScenarioError("speed: a route_length_m scenario must end with a speed > 0")
        if any(s.hold_s is None and s.to_speed_mps <= 0 for s in speed_changes):
            raise ScenarioError("manoeuvres: a permanent stop never reaches route_length_m")
    return Scenario(
        name=name,
        description=description,
        seed=seed_value,
        sample_rate_hz=rate,
        normal_force_n=normal_force,
        duration_s=duration,
        route_length_m=route,
        speed=speed,
        roughness_gd_m3=roughness,
        surfaces=surfaces,
        lane_changes=tuple(lane_changes),
        speed_changes=tuple(speed_changes),
        curves=tuple(curves),
        bumps=tuple(bumps),
        truck=truck,
    )


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a YAML scenario file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario ({exc.strerror})") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: invalid YAML: {exc}") from exc
    try:
        return parse_scenario(data, default_name=path.stem)
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from exc


def default_scenario_dirs() -> tuple[Path, ...]:
    """Where shipped scenarios live: ``<package root>/scenarios`` in the source tree and
    ``<prefix>/share/daq_driver/scenarios`` once installed."""
    here = Path(__file__).resolve()
    dirs = [here.parents[1] / "scenarios"]
    if len(here.parents) > 4:
        dirs.append(here.parents[4] / "share" / "daq_driver" / "scenarios")
    return tuple(d for d in dirs if d.is_dir())


def resolve_scenario(name_or_path: str | Path, search_dirs: Iterable[Path] = ()) -> Path:
    """A path to an existing file, or a shipped scenario name (without ``.yaml``)."""
    candidate = Path(name_or_path)
    if candidate.is_file():
        return candidate
    dirs = [*search_dirs, *default_scenario_dirs()]
    for directory in dirs:
        path = Path(directory) / f"{candidate.name}.yaml"
        if path.is_file():
            return path
    known = sorted({p.stem for d in dirs for p in Path(d).glob("*.yaml")})
    raise ScenarioError(f"scenario {str(name_or_path)!r} not found; shipped: {known}")
