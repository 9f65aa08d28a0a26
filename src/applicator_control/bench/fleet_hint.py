"""Fleet hints in the controller core: where the hinted spot is treated, and what it costs.

A truck on a dry road (its own detector says high) at 10 °F drives through a 10 m spot
another truck reported, at each speed of Table 1.1; the fix comes every `--fix-period`
s from the wheel's position. Printed per speed: where the spreader's material starts and
ends (the command's effect position, response_s after it) against the reported spot
widened by `distance_m` on each side, in metres (+ = later on the road). Then the
control step's cost with N hints held (--hints; 0: hints off, the default), fixes at
1 / fix-period Hz and steps at 100 Hz, in µs of CPU per step.

    source scripts/env.sh
    python src/applicator_control/bench/fleet_hint.py [--speeds 20 50] [--hints 10 1000]
"""

from __future__ import annotations

import argparse
import math
import time

from applicator_control.application_timing import TABLE_1_1_SPEEDS_MPH, TimingConfig
from applicator_control.control_law import ControlLawConfig, SpotTreatmentControlLaw
from applicator_control.controller_core import ControllerCore, Freshness
from applicator_control.fleet_hint import FleetHint, HintConfig
from applicator_control.treatment_record.fix_track import EARTH_RADIUS_M
from snowplow_runtime.friction_decision import FrictionDecision
from snowplow_runtime.units import fahrenheit_to_celsius, mph_to_mps

STEP_S = 0.01
L_M, RESPONSE_S = 6.0, 0.1
SPOT_M = (300.0, 310.0)
COLD_C = fahrenheit_to_celsius(10.0)


def at(distance_m: float) -> tuple[float, float]:
    return 45.0 + math.degrees(distance_m / EARTH_RADIUS_M), -93.0


def drive(speed_mps: float, hints: int, fix_period_s: float, config: HintConfig
          ) -> tuple[list[tuple[bool, float]], float, int]:
    """(command edges as (on, effect road position of the spreader), CPU s, steps) of a
    drive through the spot, with `hints` reports held (one of them the spot's)."""
    core = ControllerCore(SpotTreatmentControlLaw(ControlLawConfig()),
                          TimingConfig(wheel_to_spreader_m=L_M, response_s=RESPONSE_S),
                          Freshness(), hints=config)
    core.on_hint(FleetHint('T7', -60.0, (at(SPOT_M[0]), at(SPOT_M[1])), 0.2))
    for i in range(hints - 1):  # other reports along the road, 2 km ahead and beyond
        core.on_hint(FleetHint('T8', -60.0, (at(2000.0 + 10.0 * i), at(2010.0 + 10.0 * i)),
                               0.2))
    t = d = 0.0
    edges: list[tuple[bool, float]] = []
    fix_every = max(1, round(fix_period_s / STEP_S))
    steps = 0
    cpu = 0.0
    while d < SPOT_M[1] + config.distance_m + L_M + 3.0 * speed_mps:
        t += STEP_S
        d += speed_mps * STEP_S
        steps += 1
        start = time.process_time()
        if steps % 4 == 0:  # a 40 ms estimate batch
            core.on_estimate(t, 0.8, True)
            core.on_speed(t, speed_mps)
            core.on_decision(t, FrictionDecision.HIGH, 0.0)
            core.on_temperature(t, COLD_C)
        if steps % fix_every == 0:
            core.on_fix(t, *at(d))
        commands = core.step(t)
        cpu += time.process_time() - start
        for command in commands:
            edges.append((command.on, d - L_M + RESPONSE_S * speed_mps))
    return edges, cpu, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--speeds', type=float, nargs='+', default=TABLE_1_1_SPEEDS_MPH,
                        help='mph')
    parser.add_argument('--hints', type=int, nargs='+', default=[0, 1, 100, 1000])
    parser.add_argument('--fix-period', type=float, default=0.1, help='s between fixes')
    parser.add_argument('--distance', type=float, default=15.0, help='m, fleet_hint_distance_m')
    args = parser.parse_args()
    config = HintConfig(max_age_s=600.0, distance_m=args.distance, fix_timeout_s=2.0)
    zone = (SPOT_M[0] - args.distance, SPOT_M[1] + args.distance)
    print(f'spot {SPOT_M[0]:g}-{SPOT_M[1]:g} m, zone {zone[0]:g}-{zone[1]:g} m, L {L_M} m, '
          f'response {RESPONSE_S} s, fix every {args.fix_period} s')
    print('speed (mph)  material starts (m vs zone)  ends (m vs zone)')
    for mph in args.speeds:
        edges, _, _ = drive(mph_to_mps(mph), 1, args.fix_period, config)
        on = next(p for is_on, p in edges if is_on)
        off = next(p for is_on, p in edges if not is_on and p > on)
        print(f'{mph:11.0f}  {on - zone[0]:+27.2f}  {off - zone[1]:+16.2f}')
    print('hints held  CPU per control step (µs; 0: hints off)')
    for n in args.hints:
        _, cpu, steps = drive(mph_to_mps(30.0), max(n, 1), args.fix_period,
                              config if n else HintConfig())
        print(f'{n:10d}  {cpu / steps * 1e6:22.1f}')


if __name__ == '__main__':
    main()
