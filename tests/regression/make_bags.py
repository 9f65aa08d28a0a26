"""Create the regression input bags from the simulator, deterministically.

    python tests/regression/make_bags.py [--only NAME]

Each bag is a rosbag2 directory (version 9, MCAP) under tests/regression/bags/ with the
simulated friction-wheel samples batched as daq_node batches them (10 per message on
/friction_wheel/samples), the simulator's ground-truth μ (/ground_truth/friction) and the
RoadWatch pavement temperature at 2 Hz (/roadwatch/pavement_temperature,
sensor_msgs/Temperature in °C, 10 °F: cold enough for spot treatment). The same scenario
and seed always give the same messages.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from dataclasses import dataclass
import heapq
from pathlib import Path
import tempfile

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys.store import Typestore

from daq_driver.bag_io import McapBatchWriter, friction_typestore, open_bag
from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.scenario_export import export
from daq_driver.wheel_simulator import WheelSimulator
from snowplow_runtime.units import fahrenheit_to_celsius

HERE = Path(__file__).resolve().parent
BAG_DIR = HERE / 'bags'
PAVEMENT = '/roadwatch/pavement_temperature'
TEMPERATURE = 'sensor_msgs/msg/Temperature'
PAVEMENT_PERIOD_S = 0.5
PAVEMENT_F = 10.0


@dataclass(frozen=True)
class RegressionBag:
    """One input bag: a scenario, optionally cut short, and an optional RoadWatch gap."""

    name: str
    scenario: str
    """Shipped scenario name or YAML path."""
    duration_s: float | None = None
    """s of data; None = the scenario's own end."""
    pavement_gap_s: tuple[float, float] | None = None
    """No pavement temperature strictly between these data times (s)."""

    @property
    def path(self) -> Path:
        return BAG_DIR / self.name


BAGS: tuple[RegressionBag, ...] = (
    RegressionBag('skid_pad_20mph', 'skid_pad_20mph'),
    RegressionBag('skid_pad_50mph', 'skid_pad_50mph'),
    RegressionBag('dry_drive_manoeuvres', 'long_dry_drive', duration_s=75.0),
    RegressionBag('roadwatch_dropout', str(HERE / 'scenarios' / 'roadwatch_dropout.yaml'),
                  pavement_gap_s=(4.0, 14.0)),
    RegressionBag('rough_dry_drive', str(HERE / 'scenarios' / 'rough_dry_drive.yaml')),
    RegressionBag('bumps_onto_ice', str(HERE / 'scenarios' / 'bumps_onto_ice.yaml')),
)
"""The committed bags. The dry drive's 75 s hold two lane changes, a bump and the start
of a curve. In the dropout the temperature is stale (older than the controller's
max_temperature_age_s, 5 s) from 9 s to 14 s, while the truck reaches the ice (10.7 s):
no material until the temperature is back. The rough drive is ISO 8608 class C with
lane changes, a curve, bumps and dips; the bump drive goes onto ice and back over them."""


def bag_named(name: str) -> RegressionBag:
    """The entry of BAGS called `name`."""
    for bag in BAGS:
        if bag.name == name:
            return bag
    raise KeyError(f'no regression bag {name!r}; known: {", ".join(b.name for b in BAGS)}')


def _pavement_messages(store: Typestore, end_s: float, gap_s: tuple[float, float] | None
                       ) -> Iterator[tuple[int, bytes]]:
    """(stamp ns, CDR bytes) of the pavement temperature every PAVEMENT_PERIOD_S."""
    types = store.types
    celsius = fahrenheit_to_celsius(PAVEMENT_F)
    for k in range(int(end_s / PAVEMENT_PERIOD_S) + 1):
        stamp_ns = round(k * PAVEMENT_PERIOD_S * 1e9)
        if gap_s is not None and gap_s[0] * 1e9 < stamp_ns < gap_s[1] * 1e9:
            continue
        header = types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9,
                                                     nanosec=stamp_ns % 10**9),
            frame_id='roadwatch')
        msg = types[TEMPERATURE](header=header, temperature=celsius, variance=0.0)
        yield stamp_ns, store.serialize_cdr(msg, TEMPERATURE)


def _with_pavement(simulated: Path, output: Path, end_s: float,
                   gap_s: tuple[float, float] | None) -> None:
    """Copy the simulated bag to `output`, the pavement temperature merged in time order."""
    store = friction_typestore()
    reader = open_bag(simulated)
    writer = Writer(output, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        copies = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=store)
                  for c in reader.connections}
        pavement = writer.add_connection(PAVEMENT, TEMPERATURE, typestore=store)
        recorded = ((stamp, copies[c.id], raw) for c, stamp, raw in reader.messages())
        temperatures = ((stamp, pavement, raw)
                        for stamp, raw in _pavement_messages(store, end_s, gap_s))
        for stamp, connection, raw in heapq.merge(recorded, temperatures, key=lambda m: m[0]):
            writer.write(connection, stamp, raw)
    finally:
        writer.close()
        reader.close()


def write_bag(bag: RegressionBag, output: Path) -> None:
    """Simulate `bag`'s scenario into a new bag directory `output`."""
    scenario = load_scenario(resolve_scenario(bag.scenario))
    if bag.duration_s is not None:
        scenario = scenario.with_duration(bag.duration_s)
    with tempfile.TemporaryDirectory() as tmp:
        simulated = Path(tmp) / 'simulated'
        writer = McapBatchWriter(simulated, sample_rate_hz=scenario.sample_rate_hz)
        try:
            samples = export(WheelSimulator(scenario), [writer])
        finally:
            writer.close()
        _with_pavement(simulated, output, (samples - 1) / scenario.sample_rate_hz,
                       bag.pavement_gap_s)


def bag_size(path: Path) -> int:
    """Bytes of a bag directory."""
    return sum(f.stat().st_size for f in path.iterdir())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--only', metavar='NAME', help='write this bag only')
    args = parser.parse_args()
    bags = [bag_named(args.only)] if args.only else BAGS
    BAG_DIR.mkdir(exist_ok=True)
    for bag in bags:
        if bag.path.exists():
            for file in bag.path.iterdir():
                file.unlink()
            bag.path.rmdir()
        write_bag(bag, bag.path)
        print(f'{bag.path.relative_to(HERE.parents[1])}: {bag_size(bag.path) / 1e6:.2f} MB')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
