"""Print report Table 1.1 (available processing time L/V) reproduced from L and the speeds.

Also prints the range of wheel-to-spreader distances L that reproduces every printed row
(ms rounded half up) and the time left for processing once the applicator response is taken off.

    python -m bench.table_1_1 [--length 6.0] [--response 0.1]   (from the package root)
"""

import argparse

from applicator_control.application_timing import TABLE_1_1_SPEEDS_MPH, table_1_1
from snowplow_runtime.units import mph_to_mps

REPORT_MS = {20.0: 671, 30.0: 447, 40.0: 336, 50.0: 268}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--length', type=float, default=6.0, help='wheel to spreader, m')
    parser.add_argument('--response', type=float, default=0.1, help='applicator response, s')
    args = parser.parse_args()

    print(f'L = {args.length:.3f} m, applicator response = {1000 * args.response:.0f} ms')
    print('speed [mph]  speed [m/s]  L/V [ms]  report [ms]  L/V - response [ms]')
    for speed_mph, available_ms in table_1_1(args.length, TABLE_1_1_SPEEDS_MPH):
        speed = mph_to_mps(speed_mph)
        budget_ms = 1000.0 * (args.length / speed - args.response)
        print(
            f'{speed_mph:11.0f}  {speed:11.4f}  {available_ms:8d}  {REPORT_MS[speed_mph]:11d}'
            f'  {budget_ms:19.1f}'
        )
    low = max((ms - 0.5) / 1000.0 * mph_to_mps(mph) for mph, ms in REPORT_MS.items())
    high = min((ms + 0.5) / 1000.0 * mph_to_mps(mph) for mph, ms in REPORT_MS.items())
    print(f'L reproducing every printed row: [{low:.5f}, {high:.5f}) m')


if __name__ == '__main__':
    main()
