"""Treated coverage and waste of the running graph on dry -> ice -> dry drives, per speed.

For each speed (Table 1.1: 20, 30, 40, 50 mph) and seed, the whole graph (daq_node sim
source in real time, the three friction nodes, roadwatch_node on a simulated sensor at
--pavement-f, controller_node, relay_node sim) drives a road with several low-friction
patches. Material is placed in road coordinates as in the end-to-end test
(scripts/graph_runner.py): the spreader is wheel_to_spreader_m behind the wheel, and
material lands response_s after the relay switched. Printed per speed:

- coverage: % of the low-friction road (true μ below mu_on_below) that received material
  (target >= 95 %);
- waste: % of the treated length that was high-friction road (target <= 5 %);
- the controller's own /diagnostics: late edges, missed and over-treated metres;
- the change detector: mean decision delay from the wheel crossing a true edge to the
  sample the decision holds from (delay on/off: start/end of low friction), mean error
  of its estimated crossing time (cross on/off, negative = too early), and spurious
  decisions (no true edge of that direction in the 2 s before);
- reaction: mean (max) time from a decision's sample to the late command it caused
  (batching, friction nodes, DDS, control period: the graph's share of the delay).

Run from the workspace root, after scripts/setup.sh:

    source scripts/env.sh
    python src/applicator_control/bench/applicator_coverage.py [--seeds 1 2] [--speeds 20 50]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import os
from pathlib import Path
import random
import sys
import tempfile
import time

WORKSPACE = Path(__file__).resolve().parents[3]
for _folder in ('scripts', 'tests'):  # graph_runner, node_processes, topic_probe
    if str(WORKSPACE / _folder) not in sys.path:
        sys.path.insert(0, str(WORKSPACE / _folder))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(101, 200)))

from graph_runner import (  # noqa: E402
    Coverage,
    DetectorEdge,
    Stretch,
    controller_defaults,
    detector_edges,
    late_command_latencies,
    run_graph,
    spreader_coverage,
    threshold_edges,
    write_scenario,
)

from applicator_control.application_timing import (  # noqa: E402
    TABLE_1_1_SPEEDS_MPH,
    available_processing_time_s,
)
from snowplow_runtime.units import mph_to_mps  # noqa: E402

ROAD = (
    Stretch('dry_asphalt', 100.0), Stretch('ice', 50.0), Stretch('dry_asphalt', 80.0),
    Stretch('packed_snow', 30.0), Stretch('dry_asphalt', 80.0), Stretch('black_ice', 60.0),
    Stretch('dry_asphalt', 80.0),
)
"""480 m: an icy stretch, a short packed-snow spot and a black-ice bridge deck."""

COVERAGE_TARGET = 0.95
WASTE_TARGET = 0.05


@dataclass
class Result:
    """One drive: where material landed, what the controller and detector reported."""

    speed_mph: float
    seed: int
    coverage: Coverage
    controller: dict[str, str]
    edges: list[DetectorEdge]
    reaction_s: list[float]
    wall_s: float


def drive(speed_mph: float, seed: int, pavement_f: float, workdir: Path) -> Result:
    config = controller_defaults()
    scenario = write_scenario(workdir / f'coverage_{speed_mph:g}mph_seed{seed}.yaml',
                              speed_mph, ROAD, seed=seed)
    started = time.monotonic()
    run = run_graph(scenario, pavement_f, workdir, timeout_s=180.0)
    failed = [name for name, (code, _) in run.exits.items() if code != 0]
    if failed:
        print(f'  warning: {", ".join(failed)} did not exit cleanly', file=sys.stderr)
    coverage = spreader_coverage(run, scenario, config['wheel_to_spreader_m'],
                                 config['response_s'], config['mu_on_below'])
    edges = detector_edges(run, threshold_edges(coverage.low_friction))
    return Result(speed_mph, seed, coverage, run.controller_status, edges,
                  late_command_latencies(run), time.monotonic() - started)


COLUMNS = (
    # header, unit: one column each, right-aligned under the header
    ('speed', 'mph'), ('L/V', 'ms'), ('low-mu', 'm'), ('treated', 'm'), ('coverage', '%'),
    ('waste', '%'), ('late', 'edges'), ('missed', 'm'), ('overrun', 'm'), ('delay on', 'ms'),
    ('delay off', 'ms'), ('cross on', 'ms'), ('cross off', 'ms'), ('spurious', 'events'),
    ('reaction', 'ms'),
)


def _mean_ms(values: list[float]) -> str:
    return f'{1e3 * sum(values) / len(values):.0f}' if values else '-'


def _percent(part: float, whole: float) -> str:
    return f'{100.0 * part / whole:.1f}' if whole else '-'


def _counter(results: list[Result], key: str) -> float:
    return sum(float(r.controller.get(key, 'nan')) for r in results)


def _row(speed: float, rows: list[Result], wheel_to_spreader_m: float) -> list[str]:
    low = sum(r.coverage.low_friction_m for r in rows)
    treated = sum(r.coverage.treated_m for r in rows)
    treated_low = sum(r.coverage.treated_low_m for r in rows)
    edges = [e for r in rows for e in r.edges]
    matched = [e for e in edges if e.road_edge_m is not None]
    on = [e for e in matched if e.low_friction]
    off = [e for e in matched if not e.low_friction]
    reaction = [t for r in rows for t in r.reaction_s]
    return [
        f'{speed:.0f}',
        f'{1e3 * available_processing_time_s(wheel_to_spreader_m, mph_to_mps(speed)):.0f}',
        f'{low:.1f}', f'{treated:.1f}', _percent(treated_low, low),
        _percent(treated - treated_low, treated), f'{_counter(rows, "late_edges"):.0f}',
        f'{_counter(rows, "missed_length_m"):.1f}', f'{_counter(rows, "overrun_length_m"):.1f}',
        _mean_ms([e.decision_delay_s for e in on]), _mean_ms([e.decision_delay_s for e in off]),
        _mean_ms([e.crossing_error_s for e in on]), _mean_ms([e.crossing_error_s for e in off]),
        str(len(edges) - len(matched)),
        f'{_mean_ms(reaction)} ({1e3 * max(reaction):.0f})' if reaction else '-',
    ]


def print_table(results: list[Result]) -> None:
    length = controller_defaults()['wheel_to_spreader_m']
    table = [[name for name, _ in COLUMNS], [f'[{unit}]' for _, unit in COLUMNS]]
    for speed in sorted({r.speed_mph for r in results}):
        table.append(_row(speed, [r for r in results if r.speed_mph == speed], length))
    widths = [max(len(row[i]) for row in table) for i in range(len(COLUMNS))]
    print()
    for row in table:
        print('  '.join(cell.rjust(width) for cell, width in zip(row, widths, strict=True)))
    print(f'\ntargets: coverage >= {100 * COVERAGE_TARGET:.0f} %, '
          f'waste <= {100 * WASTE_TARGET:.0f} %; totals over {len(results)} drive(s), '
          f'{len({r.seed for r in results})} seed(s) per speed')
    missed = [f'{r.speed_mph:g} mph seed {r.seed}' for r in results
              if not (r.coverage.coverage >= COVERAGE_TARGET
                      and r.coverage.waste <= WASTE_TARGET)]
    print('every drive met both targets' if not missed
          else f'targets missed on: {", ".join(missed)}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--speeds', type=float, nargs='+', default=list(TABLE_1_1_SPEEDS_MPH),
                        help='truck speeds, mph')
    parser.add_argument('--seeds', type=int, nargs='+', default=[1, 2],
                        help='simulator noise seeds, one drive each per speed')
    parser.add_argument('--pavement-f', type=float, default=10.0,
                        help='pavement temperature sent by the simulated RoadWatch, °F')
    args = parser.parse_args()
    results: list[Result] = []
    with tempfile.TemporaryDirectory(prefix='applicator_coverage_') as tmp:
        for speed in args.speeds:
            for seed in args.seeds:
                result = drive(speed, seed, args.pavement_f, Path(tmp))
                results.append(result)
                c = result.coverage
                treated = ', '.join(f'{a:.1f}-{b:.1f}' for a, b in c.treated) or 'none'
                low = ', '.join(f'{a:.1f}-{b:.1f}' for a, b in c.low_friction)
                print(f'{speed:g} mph seed {seed}: coverage {100 * c.coverage:.1f} %, waste '
                      f'{100 * c.waste:.1f} % ({result.wall_s:.0f} s); low friction {low} m;'
                      f' treated {treated} m', flush=True)
    print_table(results)


if __name__ == '__main__':
    main()
