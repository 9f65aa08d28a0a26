"""Drive the snowplow graph through a simulated scenario, with a live status and a plot.

Starts every node of the graph from the installed workspace: the RoadWatch driver on a
simulated sensor (a pty), the friction nodes, the controller, the relay (sim backend),
and once they are matched the DAQ's simulator on the scenario, in real time. While it
runs, a status line shows speed, μ, the low-friction decision, the pavement temperature
and the relay. The demo ends by itself when the scenario is over; Ctrl-C (or SIGTERM)
stops it earlier, cleanly. Every node is then stopped with SIGINT (the relay drives its
output OFF), a summary is printed (decision transitions and their delays, where material
landed) and the run is plotted like report Fig. 2.5, with the relay timeline. Beside the
graph, the simulated J1939 bus and GNSS receiver (vehicle_bus_node, gnss_node) drive the
same scenario, and treatment_logger_node records the drive with the receiver's positions
to <results>/<scenario>.gpkg, and the shift report of that record
(totals, <scenario>_shift.png map, <scenario>.csv, <scenario>.html) is printed.

Exits 0 when every node stopped cleanly and the relay ended OFF, 1 otherwise.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
import math
import os
from pathlib import Path
import signal
import sys
import tempfile
import threading
import time
from types import FrameType, TracebackType

import numpy as np

WORKSPACE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(WORKSPACE / 'tests'))  # topic_probe, the recorder graph_runner uses

from graph_runner import (  # noqa: E402
    ESTIMATE,
    EVENT,
    NODES,
    PAVEMENT,
    SAMPLES,
    STATE,
    TAIL_S,
    Coverage,
    DetectorEdge,
    GraphRun,
    SimulatedDrive,
    WheelTrack,
    controller_defaults,
    detector_edges,
    per_sample,
    relay_on_intervals,
    spreader_coverage,
    stamp_seconds,
    transition_edges,
)
from treatment_feed import TreatmentLogger  # noqa: E402

from applicator_control.treatment_record import shift_report  # noqa: E402
from daq_driver.errors import ScenarioError  # noqa: E402
from daq_driver.route_features import surface_mu  # noqa: E402
from daq_driver.scenario import load_scenario, resolve_scenario  # noqa: E402
from friction_msgs.msg import FrictionEstimate  # noqa: E402
from snowplow_runtime.units import (  # noqa: E402
    celsius_to_fahrenheit,
    fahrenheit_to_celsius,
    mph_to_mps,
)

from snowplow_graph import VEHICLE_INPUTS  # noqa: E402

DEFAULT_SCENARIO = 'skid_pad_30mph'
RESULTS = WORKSPACE / 'results' / 'demo'
MPS_PER_MPH = mph_to_mps(1.0)
FILTER_NAMES = {
    FrictionEstimate.FILTER_BUTTERWORTH: 'Butterworth',
    FrictionEstimate.FILTER_HANN_MEAN: 'Hann mean',
    FrictionEstimate.FILTER_BIASED_QMF: 'biased QMF',
    FrictionEstimate.FILTER_ACCEL_AIDED: 'accelerometer-aided',
    FrictionEstimate.FILTER_FUSED: 'fused',
}


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split('\n\n')[0],
        epilog='The demo ends by itself when the scenario is over (unattended); '
               'Ctrl-C stops it earlier, cleanly, and still prints the summary and the plot.')
    parser.add_argument('--scenario', default=DEFAULT_SCENARIO, metavar='NAME|PATH',
                        help=f'shipped scenario name or YAML path (default: {DEFAULT_SCENARIO})')
    parser.add_argument('--pavement-f', type=float, default=10.0, metavar='F',
                        help='pavement temperature of the simulated RoadWatch, °F (default: 10, '
                             'below 15 °F so spot treatment applies)')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after this many seconds of driving (default: the scenario)')
    parser.add_argument('--results-dir', type=Path, default=RESULTS, metavar='DIR',
                        help='where the plot <scenario>.png, the treatment record '
                             '<scenario>.gpkg and its report go (default: results/demo)')
    args = parser.parse_args(argv)
    if args.duration is not None and args.duration <= 0:
        parser.error('--duration must be positive')
    try:
        args.scenario = resolve_scenario(args.scenario)
    except ScenarioError as error:
        parser.error(str(error))
    return args


class StopRequest:
    """Set by SIGINT or SIGTERM; the waits of the drive poll it."""

    def __init__(self) -> None:
        self.signal_name: str | None = None

    def __call__(self) -> bool:
        return self.signal_name is not None

    def handle(self, signum: int, _frame: FrameType | None) -> None:
        self.signal_name = self.signal_name or signal.Signals(signum).name


class StatusLine:
    """The live status, about twice a second: in place on a terminal, else a line every 5 s."""

    PERIOD_S = 0.5
    LOG_PERIOD_S = 5.0

    def __init__(self, drive: SimulatedDrive) -> None:
        self._drive = drive
        self._tty = sys.stdout.isatty()
        self._lock = threading.Lock()
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self) -> StatusLine:
        self._thread.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self._done.set()
        self._thread.join()
        if self._tty:
            print(flush=True)

    def say(self, message: str) -> None:
        """Print a line of its own above the status line."""
        with self._lock:
            print(f'\r\x1b[K{message}' if self._tty else message, flush=True)

    def _loop(self) -> None:
        logged = -math.inf
        while not self._done.wait(self.PERIOD_S):
            text = status_text(self._drive)
            with self._lock:
                if self._tty:
                    print(f'\r\x1b[K{text}', end='', flush=True)
                elif time.monotonic() - logged >= self.LOG_PERIOD_S:
                    logged = time.monotonic()
                    print(text, flush=True)


def newest_mu(estimates: Sequence[FrictionEstimate]) -> float | None:
    """The newest valid μ of the last few estimate batches."""
    for estimate in reversed(estimates[-20:]):
        for mu, valid in zip(reversed(estimate.mu), reversed(estimate.valid), strict=True):
            if valid:
                return float(mu)
    return None


def status_text(drive: SimulatedDrive) -> str:
    """Time driven, speed, μ, decision, pavement temperature and relay, as one line."""
    if not drive.daq_started:
        return f'[demo] starting the graph: {len(drive.joined())}/{len(NODES)} nodes joined'
    samples, states = drive.messages(SAMPLES), drive.messages(STATE)
    driven_s = (samples[-1].first_sequence + len(samples[-1].speed)) / samples[-1].sample_rate \
        if samples else 0.0
    events, pavement = drive.messages(EVENT), drive.messages(PAVEMENT)
    mu = newest_mu(drive.messages(ESTIMATE))
    speed = f'{samples[-1].speed[-1] / MPS_PER_MPH:5.1f} mph' if samples else '  --- mph'
    decision = 'LOW' if events and events[-1].low_friction else 'ok'
    if pavement:
        celsius = pavement[-1].temperature
        temperature = f'{celsius_to_fahrenheit(celsius):5.1f} °F ({celsius:5.1f} °C)'
    else:
        temperature = '--- °F'
    relay = 'relay ---'
    if states:
        relay = f'relay {"ON" if states[-1].applicator_on else "OFF"}'
        if states[-1].fault:
            relay += f' fault: {states[-1].fault}'
    return (f'[demo] {driven_s:6.1f} s  {speed}  '
            f'μ {"----" if mu is None else f"{mu:4.2f}"}  {decision:<3}  '
            f'pavement {temperature}  {relay}')


@dataclass(frozen=True)
class Analysis:
    """The recording in road coordinates."""

    track: WheelTrack
    coverage: Coverage
    decisions: list[DetectorEdge]


def analyse(run: GraphRun, scenario: Path, config: dict[str, object]) -> Analysis | None:
    """Where the wheel was, what the detector decided and where material landed
    (None if no wheel sample was recorded)."""
    if not run.samples:
        return None
    coverage = spreader_coverage(run, scenario, config['wheel_to_spreader_m'],
                                 config['response_s'], config['mu_on_below'])
    return Analysis(WheelTrack(run.samples), coverage,
                    detector_edges(run, transition_edges(scenario, config['mu_on_below'])))


def summary(run: GraphRun, analysis: Analysis | None, scenario: Path,
            pavement_f: float) -> list[str]:
    """The summary lines: the drive, each decision transition, treatment, the relay."""
    lines = [f'summary of {scenario.stem}, pavement {pavement_f:g} °F '
             f'({fahrenheit_to_celsius(pavement_f):.1f} °C):']
    if analysis is None:
        lines.append('  nothing driven: the DAQ had not sent any sample')
    else:
        track = analysis.track
        driven_s = track.time_s[-1] - track.t0
        lines.append(f'  drove {track.position_m[-1]:.1f} m in {driven_s:.1f} s')
        if run.estimates:  # later than the wheel's first sample when discovery was slow
            first = float(track.position(stamp_seconds(run.estimates[0].header.stamp)))
            lines.append(f'  friction estimated from {first:.1f} m on')
        for edge in analysis.decisions:
            what = f'  decision {"LOW" if edge.low_friction else "ok "} at {edge.wheel_m:6.1f} m,'\
                   f' {edge.time_s:5.1f} s: '
            if edge.road_edge_m is None:
                what += 'no transition zone of that direction before it'
            else:
                what += (f'detection delay {1e3 * edge.decision_delay_s:4.0f} ms from the '
                         f'middle of the transition zone at {edge.road_edge_m:.1f} m')
            lines.append(what)
        if not analysis.decisions:
            lines.append('  no decision transitions')
        c = analysis.coverage
        share = f' ({100 * c.coverage:.0f} %)' if c.low_friction_m else ''
        lines.append(f'  treated {c.treated_low_m:.1f} m of the {c.low_friction_m:.1f} m of '
                     f'low-friction road under the spreader{share}; applied '
                     f'{c.treated_m - c.treated_low_m:.1f} m on high-friction road')
    if run.states:
        final = run.states[-1]
        fault = f', fault: {final.fault}' if final.fault else ''
        lines.append(f'  relay {"ON" if final.applicator_on else "OFF"} at the end '
                     f'(output {"high" if final.relay_output else "low"}{fault})')
    else:
        lines.append('  relay state unknown: relay_node published none')
    return lines


def plot(run: GraphRun, analysis: Analysis, scenario: Path, config: dict[str, object],
         pavement_f: float, path: Path) -> None:
    """Raw and filtered force, μ against the truth, the decision and the relay under the
    spreader, all against road position (report Fig. 2.5, plus the applicator)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    track = analysis.track
    loaded = load_scenario(scenario)

    def road(seq: np.ndarray) -> np.ndarray:
        return track.position(track.t0 + seq / track.rate)

    seq, force = per_sample(run.samples, 'lateral_force')
    est_seq, mu = per_sample(run.estimates, 'mu')
    _, filtered = per_sample(run.estimates, 'filtered_force')
    _, valid = per_sample(run.estimates, 'valid')
    valid = valid.astype(bool)
    x, est_x = road(seq), road(est_seq)
    normal_n = run.estimates[0].normal_force if run.estimates else loaded.normal_force_n
    end_m = float(track.position_m[-1])
    road_m = np.linspace(0.0, end_m, 4000)
    true_mu = surface_mu(road_m, loaded.surfaces)
    speed_mph = float(np.mean([np.mean(b.speed) for b in run.samples])) / MPS_PER_MPH

    figure, axes = plt.subplots(4, 1, sharex=True, figsize=(11, 9),
                                gridspec_kw={'height_ratios': [3, 2, 1, 1]})
    force_ax, mu_ax, decision_ax, relay_ax = axes
    force_ax.plot(x, force, lw=0.3, color='0.65', label='original force (load cell)')
    name = FILTER_NAMES.get(run.estimates[0].filter_type, 'filter') if run.estimates \
        else 'filter'
    force_ax.plot(est_x, np.where(valid, filtered, np.nan), lw=1.2, color='tab:blue',
                  label=f'filtered force ({name})')
    force_ax.plot(road_m, true_mu * normal_n, 'k--', lw=0.8, label='true μ·F_N')
    force_ax.set_ylabel('lateral force [N]')
    low, high = force_ax.get_ylim()
    force_ax.set_ylim(low, high + 0.2 * (high - low))  # room for the legend
    force_ax.legend(loc='upper right', fontsize=8, ncols=3)

    mu_ax.plot(est_x, np.where(valid, mu, np.nan), lw=1.0, color='tab:blue',
               label='μ estimate')
    mu_ax.plot(road_m, true_mu, 'k--', lw=0.8, label='true μ (scenario)')
    mu_ax.axhline(config['mu_on_below'], color='tab:red', lw=0.6, ls=':',
                  label=f'low below {config["mu_on_below"]}')
    mu_ax.set_ylabel('μ')
    mu_ax.legend(loc='lower left', fontsize=8)

    decided = [False, *(e.low_friction for e in analysis.decisions)]
    decision_ax.step([0.0, *(e.wheel_m for e in analysis.decisions), end_m],
                     [*decided, decided[-1]], where='post', color='tab:purple')
    decision_ax.set_yticks([0, 1], ['ok', 'LOW'])
    decision_ax.set_ylabel('decision')

    states = sorted(run.states, key=lambda s: stamp_seconds(s.header.stamp))
    stamps = np.array([stamp_seconds(s.header.stamp) for s in states])
    under = track.position(stamps + config['response_s']) - config['wheel_to_spreader_m']
    relay_ax.step(under, [int(s.applicator_on) for s in states], where='post',
                  color='tab:green', label='relay ON (at the spreader, on the road)')
    relay_ax.set_yticks([0, 1], ['OFF', 'ON'])
    relay_ax.set_ylabel('relay')
    relay_ax.set_xlabel('road position of the friction wheel (relay: of the spreader) [m]')
    relay_ax.legend(loc='upper left', fontsize=8)

    for axis in axes:
        for start, stop in analysis.coverage.low_friction:
            axis.axvspan(start, stop, color='tab:cyan', alpha=0.12, lw=0)
    for edge in transition_edges(scenario, config['mu_on_below']):
        for axis in axes:
            axis.axvline(edge.at_m, color='0.4', lw=0.6, ls='--')
    spread = relay_on_intervals(run.states)
    last_off_m = float(track.position(spread[-1][1] + config['response_s'])
                       - config['wheel_to_spreader_m']) if spread else end_m
    for axis in axes:
        axis.axvline(end_m, color='k', lw=0.8)  # the end of the drive
    relay_ax.set_xlim(0.0, max(end_m, last_off_m) + 0.01 * end_m)
    force_ax.set_title(f'{scenario.stem}: {speed_mph:.0f} mph, pavement {pavement_f:g} °F\n'
                       'shaded: true low friction; dashed: middle of a transition zone; '
                       'solid: end of the drive', fontsize=10)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _shown(path: Path) -> str:
    return str(path.relative_to(WORKSPACE)) if path.is_relative_to(WORKSPACE) else str(path)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    sys.stdout.reconfigure(line_buffering=True)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    stop = StopRequest()
    signal.signal(signal.SIGINT, stop.handle)
    signal.signal(signal.SIGTERM, stop.handle)
    config = controller_defaults()
    error: Exception | None = None
    logger = TreatmentLogger(args.results_dir / f'{args.scenario.stem}.gpkg', route_fix=False)
    with tempfile.TemporaryDirectory(prefix='snowplow_demo_') as workdir:
        drive = SimulatedDrive(args.scenario, args.pavement_f, Path(workdir),
                               stop_requested=stop, vehicle_sims=True)
        try:
            with logger, drive, StatusLine(drive) as status:
                status.say(f'[demo] starting {len(NODES) + 2 + len(VEHICLE_INPUTS)} nodes; '
                           'Ctrl-C stops the demo')
                drive.wait(lambda: logger.joined() or stop(), 30)
                if drive.start_daq():
                    status.say(f'[demo] graph matched: driving {args.scenario.stem}')
                    if drive.wait(drive.daq_ended, args.duration or math.inf):
                        status.say('[demo] end of the scenario')
                        drive.wait(stop, TAIL_S)
                    elif not stop():
                        status.say(f'[demo] --duration {args.duration:g} s reached')
                reason = f'{stop.signal_name}: ' if stop() else ''
                status.say(f'[demo] {reason}stopping every node')
        except RuntimeError as exc:  # a node exited, or the graph did not come up
            error = exc
            print(f'[demo] {exc}', file=sys.stderr)
    run = drive.run
    if run is None:
        return 1
    exits = {**run.exits, 'treatment_logger_node': logger.exit or (1, 'never started')}
    failed = {name: out for name, (code, out) in exits.items() if code != 0}
    for name, output in failed.items():
        print(f'[demo] {name} exited with {exits[name][0]}:\n{output}', file=sys.stderr)
    analysis = analyse(run, args.scenario, config)
    for line in summary(run, analysis, args.scenario, args.pavement_f):
        print(f'[demo] {line}')
    if analysis is not None:
        path = args.results_dir / f'{args.scenario.stem}.png'
        plot(run, analysis, args.scenario, config, args.pavement_f, path)
        print(f'[demo] plot: {_shown(path)}')
    problems = [str(error)] if error else []
    print(f'[demo] treatment record: {_shown(logger.record)}')
    if shift_report.main([str(logger.record), '--png',
                          str(args.results_dir / f'{args.scenario.stem}_shift.png'),
                          '--csv', str(logger.record.with_suffix('.csv')),
                          '--html', str(logger.record.with_suffix('.html'))]) != 0:
        problems.append('no shift report of the treatment record')
    if failed:
        problems.append(f'{", ".join(failed)} did not stop cleanly')
    if not run.states or run.states[-1].applicator_on:
        problems.append('the relay did not end OFF')
    if problems:
        print(f'[demo] FAILED: {"; ".join(problems)}', file=sys.stderr)
        return 1
    print(f'[demo] all {len(exits)} nodes stopped cleanly, relay OFF')
    return 0


if __name__ == '__main__':
    sys.exit(main())
