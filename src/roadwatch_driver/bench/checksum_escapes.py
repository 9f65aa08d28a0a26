"""Two-bit errors of RoadWatch frames: how many the checksum passes, and what is published.

    python src/roadwatch_driver/bench/checksum_escapes.py [--frames 100] [--seed 1]

For random sent temperatures (air −20…60 °F, pavement 0…40 °F), every frame with two of
its 112 bits flipped is decoded; each one that decodes to values never sent is fed, alone
among good frames at 2 Hz, to the plausibility filter with the node's defaults. Prints
how many passed the checksum, how many the filter accepted and by how much those moved.
"""

from __future__ import annotations

import argparse
import itertools
import random

from roadwatch_driver.frame import FrameDecoder, Reading, encode_counts
from roadwatch_driver.plausibility import PlausibilityConfig, PlausibilityFilter
from snowplow_runtime.units import fahrenheit_to_celsius

DEGF = 5.0 / 9.0
CONFIG = PlausibilityConfig(max_rate_c_per_s=10.0 * DEGF / 60.0, tolerance_c=0.5 * DEGF,
                            confirm_frames=3, line_c=fahrenheit_to_celsius(15.0),
                            max_gap_s=3.0)
PERIOD_S = 0.5


def decode(frame: bytes) -> Reading | None:
    readings = FrameDecoder().feed(frame, 0.0)
    return readings[0] if len(readings) == 1 else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=100)
    parser.add_argument('--seed', type=int, default=1)
    arguments = parser.parse_args()
    rng = random.Random(arguments.seed)
    flips = escaped = accepted = crossed = 0
    largest_f = 0.0
    for _ in range(arguments.frames):
        sent = encode_counts(rng.randint(-200, 600), rng.randint(0, 400))
        truth = decode(sent)
        gate = PlausibilityFilter(CONFIG)
        time_s = 0.0
        for _ in range(3):
            gate.update(Reading(truth.air_temperature_c, truth.pavement_temperature_c, time_s))
            time_s += PERIOD_S
        for first, second in itertools.combinations(range(8 * len(sent)), 2):
            corrupted = bytearray(sent)
            for bit in (first, second):
                corrupted[bit // 8] ^= 1 << bit % 8
            flips += 1
            bad = decode(bytes(corrupted))
            if bad is None or (bad.air_temperature_c, bad.pavement_temperature_c) == (
                    truth.air_temperature_c, truth.pavement_temperature_c):
                continue
            escaped += 1
            if gate.update(Reading(bad.air_temperature_c, bad.pavement_temperature_c,
                                   time_s)) is not None:
                accepted += 1
                moved_f = max(abs(bad.air_temperature_c - truth.air_temperature_c),
                              abs(bad.pavement_temperature_c - truth.pavement_temperature_c))
                largest_f = max(largest_f, moved_f / DEGF)
                crossed += (bad.pavement_temperature_c < CONFIG.line_c) != (
                    truth.pavement_temperature_c < CONFIG.line_c)
            time_s += PERIOD_S
            gate.update(Reading(truth.air_temperature_c, truth.pavement_temperature_c, time_s))
            time_s += PERIOD_S
    print(f'{arguments.frames} sent frames, {flips} two-bit errors')
    print(f'  decoded to values never sent: {escaped} ({100 * escaped / flips:.2f} %)')
    print(f'  of those accepted by the plausibility filter: {accepted} '
          f'({100 * accepted / max(escaped, 1):.1f} %), largest change {largest_f:.1f} degF, '
          f'{crossed} across the 15 degF line')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
