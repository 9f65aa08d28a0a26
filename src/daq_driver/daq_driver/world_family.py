"""A family of simulated worlds drawn from ranges, and its fixed train / held-out split.

A world is one truck on one kind of road: the wheel's parameters (:class:`WheelParameters`:
suspension, tyre, steering load, sensors), the dashpot preload, the ISO 8608 roughness
(§1.3.2) with class D patches, and road features (potholes, expansion joints, frost
heaves). :func:`draw_world` draws one from a seeded generator within :class:`WorldRanges`;
:func:`world` gives draw ``index`` of a split, so train and held-out draws are fixed and
disjoint. :meth:`World.apply` puts a world under any scenario.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np

from daq_driver.scenario_model import DEFAULT_NORMAL_FORCE_N, ROUGHNESS_LEVELS_M3, Bump, Scenario
from daq_driver.wheel_simulator import WheelParameters

Range = tuple[float, float]

ISO_CLASS_BOUNDS_M3: dict[str, Range] = {
    "A": (8e-6, 32e-6),
    "B": (32e-6, 128e-6),
    "C": (128e-6, 512e-6),
    "D": (512e-6, 2048e-6),
}
"""ISO 8608 G_d(n0) bounds of each class at n0 = 0.1 cycle/m (A starts at half of B's
lower bound); a class is drawn log-uniformly between its bounds."""

SPLIT_OFFSETS = {"train": 0, "held_out": 1_000_000}
"""World seed = offset + index: train draws 0-999 999, held-out draws from 1 000 000."""
SPLIT_SIZE = 1_000_000
RUNS_PER_WORLD = 1000
"""Simulator seeds of a world: world seed x RUNS_PER_WORLD + run (disjoint across worlds)."""
FAMILY_ENTROPY = 14
"""Mixed into every world's SeedSequence, so world seeds do not collide with run seeds."""


@dataclass(frozen=True)
class WorldRanges:
    """Ranges the family draws from (uniform unless said otherwise; scales multiply the
    nominal :class:`WheelParameters` value)."""

    roughness_classes: tuple[str, ...] = ("A", "B", "C")
    """Class of draw ``index`` is ``roughness_classes[index % len]`` (stratified)."""
    class_d_share: Range = (0.0, 0.1)
    """Share of the road in class D patches ..."""
    class_d_patch_length_m: Range = (20.0, 80.0)
    """... each this long."""
    preload_n: Range = (1000.0, 1800.0)
    wheel_mass_scale: Range = (0.7, 1.3)
    tyre_stiffness_scale: Range = (0.7, 1.3)
    damping_scale: Range = (0.7, 1.3)
    relaxation_length_m: Range = (0.2, 0.6)
    cornering_stiffness_scale: Range = (0.7, 1.3)
    """Scales the slip sensitivity (force change per relative slip-angle change)."""
    slip_saturation: Range = (0.0, 1.5)
    """c of tanh(c r) / c: the slip curve saturates, unlike the linear steering model."""
    lateral_inertia_mass_kg: Range = (10.0, 40.0)
    """Inertial load m a_y of the wheel assembly on the load cell (independent of mu)."""
    force_noise_std_n: Range = (5.0, 25.0)
    accel_noise_std_mps2: Range = (0.02, 0.2)
    accel_bias_mps2: Range = (-0.3, 0.3)
    accel_cross_axis: Range = (-0.05, 0.05)
    pothole_depth_m: Range = (0.01, 0.04)
    pothole_length_m: Range = (0.3, 1.0)
    pothole_every_m: Range = (150.0, 600.0)
    joint_height_m: Range = (0.01, 0.025)
    joint_length_m: Range = (0.1, 0.3)
    joint_every_m: Range = (100.0, 400.0)
    frost_heave_height_m: Range = (0.01, 0.04)
    frost_heave_length_m: Range = (2.0, 8.0)
    frost_heave_every_m: Range = (300.0, 1500.0)


@dataclass(frozen=True)
class World:
    """One drawn world: what :meth:`apply` changes in a scenario, and the wheel."""

    name: str
    seed: int
    roughness_class: str
    roughness_gd_m3: float
    preload_n: float
    params: WheelParameters
    bumps: tuple[Bump, ...] = ()

    def apply(self, scenario: Scenario) -> Scenario:
        """The scenario on this world's road, with this world's preload; its own bumps
        are kept and the world's road features added."""
        return replace(
            scenario,
            roughness_gd_m3=self.roughness_gd_m3,
            normal_force_n=self.preload_n,
            bumps=scenario.bumps + self.bumps,
        )

    def run_seed(self, run: int) -> int:
        """Simulator seed of run ``run`` (0 <= run < RUNS_PER_WORLD) in this world."""
        if not 0 <= run < RUNS_PER_WORLD:
            raise ValueError(f"run must be in [0, {RUNS_PER_WORLD}), got {run}")
        return self.seed * RUNS_PER_WORLD + run


NOMINAL_WORLD = World(
    name="nominal",
    seed=0,
    roughness_class="B",
    roughness_gd_m3=ROUGHNESS_LEVELS_M3["average"],
    preload_n=DEFAULT_NORMAL_FORCE_N,
    params=WheelParameters(),
)
"""Today's simulator: class B, 1500 N, default WheelParameters, no extra features."""


def _uniform(rng: np.random.Generator, bounds: Range) -> float:
    return float(rng.uniform(*bounds))


def _log_uniform(rng: np.random.Generator, bounds: Range) -> float:
    return float(math.exp(rng.uniform(math.log(bounds[0]), math.log(bounds[1]))))


def _repeating(rng: np.random.Generator, height_m: float, length: Range,
               every: Range) -> Bump:
    spacing = _uniform(rng, every)
    return Bump(start_m=_uniform(rng, (0.0, spacing)), height_m=height_m,
                length_m=_uniform(rng, length), repeat_every_m=spacing, count=None)


def draw_world(rng: np.random.Generator, ranges: WorldRanges = WorldRanges(), *,
               roughness_class: str | None = None, name: str = "drawn",
               seed: int = 0) -> World:
    """Draw one world from ``ranges`` (class drawn too unless ``roughness_class``)."""
    r = ranges
    nominal = WheelParameters()
    if roughness_class is None:
        roughness_class = str(rng.choice(r.roughness_classes))
    if roughness_class not in ISO_CLASS_BOUNDS_M3:
        raise ValueError(f"unknown ISO 8608 class {roughness_class!r}")
    gd = _log_uniform(rng, ISO_CLASS_BOUNDS_M3[roughness_class])
    share = _uniform(rng, r.class_d_share)
    patch = _uniform(rng, r.class_d_patch_length_m)
    every = patch / share if share > 0 else 0.0
    params = replace(
        nominal,
        wheel_mass_kg=nominal.wheel_mass_kg * _uniform(rng, r.wheel_mass_scale),
        tyre_stiffness_n_per_m=nominal.tyre_stiffness_n_per_m
        * _uniform(rng, r.tyre_stiffness_scale),
        damping_ratio=nominal.damping_ratio * _uniform(rng, r.damping_scale),
        relaxation_length_m=_uniform(rng, r.relaxation_length_m),
        slip_sensitivity=nominal.slip_sensitivity * _uniform(rng, r.cornering_stiffness_scale),
        slip_saturation=_uniform(rng, r.slip_saturation),
        lateral_inertia_mass_kg=_uniform(rng, r.lateral_inertia_mass_kg),
        force_noise_std_n=_uniform(rng, r.force_noise_std_n),
        accel_noise_std_mps2=_uniform(rng, r.accel_noise_std_mps2),
        lateral_accel_bias_mps2=_uniform(rng, r.accel_bias_mps2),
        vertical_accel_bias_mps2=_uniform(rng, r.accel_bias_mps2),
        accel_cross_axis=_uniform(rng, r.accel_cross_axis),
        rough_patch_every_m=every,
        rough_patch_start_m=_uniform(rng, (0.0, every)) if every else 0.0,
        rough_patch_length_m=patch if every else 0.0,
        rough_patch_gd_m3=_log_uniform(rng, ISO_CLASS_BOUNDS_M3["D"]),
    )
    pothole = _repeating(rng, -_uniform(rng, r.pothole_depth_m), r.pothole_length_m,
                         r.pothole_every_m)
    joint_height = _uniform(rng, r.joint_height_m) * (1.0 if rng.random() < 0.5 else -1.0)
    joint = _repeating(rng, joint_height, r.joint_length_m, r.joint_every_m)
    heave = _repeating(rng, _uniform(rng, r.frost_heave_height_m), r.frost_heave_length_m,
                       r.frost_heave_every_m)
    preload = _uniform(rng, r.preload_n)
    return World(name, seed, roughness_class, gd, preload, params, (pothole, joint, heave))


def world_seed(split: str, index: int) -> int:
    """The fixed seed of draw ``index`` of ``split`` ('train' or 'held_out')."""
    if split not in SPLIT_OFFSETS:
        raise ValueError(f"unknown split {split!r}, use one of {sorted(SPLIT_OFFSETS)}")
    if not 0 <= index < SPLIT_SIZE:
        raise ValueError(f"index must be in [0, {SPLIT_SIZE}), got {index}")
    return SPLIT_OFFSETS[split] + index


def world(split: str, index: int, ranges: WorldRanges = WorldRanges()) -> World:
    """Draw ``index`` of ``split``: class ``roughness_classes[index % len]``, the rest
    from a generator seeded by the world seed alone (reproducible, order-free)."""
    seed = world_seed(split, index)
    rng = np.random.default_rng(np.random.SeedSequence([FAMILY_ENTROPY, seed]))
    klass = ranges.roughness_classes[index % len(ranges.roughness_classes)]
    return draw_world(rng, ranges, roughness_class=klass, name=f"{split}/{index}", seed=seed)

