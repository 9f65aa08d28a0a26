"""Latency of the in-cab display, from a friction estimate to the screen, in a browser.

    python bench/cab_display_latency.py [--duration 60] [--rate 10] [--push-period 0.1]

This process publishes one-sample friction estimates on /friction/estimate at `--rate`,
each stamped with the time it leaves here, to the installed cab_display_node; a headless
Chromium shows its page. The page records, for every new estimate it draws, the
estimate's stamp and the time of the next animation frame (the paint). Both are on the
system clock of this one machine. It prints the latency's percentiles and checks that
the page fits a 1024x600 screen at 100 % and 200 % zoom, in the night and day themes.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from std_msgs.msg import Header

from applicator_control.qos import ESTIMATE_QOS
from friction_msgs.msg import FrictionEstimate

from _paths import RESULTS, isolate_dds  # also puts scripts/ and tests/ on sys.path
from cab_browser import chromium, free_port
from node_processes import interrupt, start
from topic_probe import TopicProbe

FITS = """
const root = document.documentElement;
const buttons = [...document.querySelectorAll('button')].map((b) => b.getBoundingClientRect());
return {overflow_x: root.scrollWidth - root.clientWidth,
        smallest_button_px: Math.min(...buttons.map((r) => Math.min(r.width, r.height))),
        buttons_in_first_screen: buttons.every((r) => r.bottom <= innerHeight)};
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='s of estimates')
    parser.add_argument('--rate', type=float, default=10.0, help='Hz of estimates')
    parser.add_argument('--push-period', type=float, default=0.1,
                        help='s between the display node\'s updates to the page')
    args = parser.parse_args()
    isolate_dds()
    port = free_port()
    display = start('applicator_control', 'cab_display_node', '--ros-args',
                    '-p', f'port:={port}', '-p', f'push_period_s:={args.push_period}')
    try:
        with TopicProbe('cab_latency_probe') as probe, chromium() as driver:
            estimates = probe.publisher('/friction/estimate', FrictionEstimate, ESTIMATE_QOS)
            assert probe.wait_for(lambda: estimates.get_subscription_count() > 0, 30)
            driver.get(f'http://127.0.0.1:{port}/')
            assert probe.wait_for(
                lambda: driver.execute_script('return window.cabSnapshots') > 0, 30)
            clock = probe.node.get_clock()
            sent = 0
            next_send = time.monotonic()
            end = next_send + args.duration
            while next_send < end:
                time.sleep(max(0.0, next_send - time.monotonic()))
                mu = 0.2 + 0.6 * (sent % 50) / 50
                estimates.publish(FrictionEstimate(
                    header=Header(stamp=clock.now().to_msg()), mu=[mu], valid=[True],
                    sample_rate=400.0, speed=[13.4]))
                sent += 1
                next_send += 1.0 / args.rate
            probe.wait_for(lambda: False, 0.5)
            shown = driver.execute_script('return window.cabLatency')
            snapshots = driver.execute_script('return window.cabSnapshots')
            RESULTS.mkdir(exist_ok=True)
            layouts = {}
            for theme in ('night', 'day'):
                driver.execute_script(f'document.documentElement.dataset.theme = "{theme}"')
                driver.save_screenshot(str(RESULTS / f'cab_display_1024x600_{theme}.png'))
                layouts[f'1024x600 100 % {theme}'] = driver.execute_script(FITS)
        with chromium(zoom=2.0) as zoomed:
            zoomed.get(f'http://127.0.0.1:{port}/')
            time.sleep(1.0)
            zoomed.save_screenshot(str(RESULTS / 'cab_display_1024x600_zoom200.png'))
            layouts['1024x600 200 % night'] = zoomed.execute_script(FITS)
    finally:
        code, output = interrupt(display)
        if code != 0:
            print(output)
    latency_ms = np.array([shown_ms - stamp * 1000.0 for stamp, shown_ms in shown])
    print(f'estimates sent: {sent} at {args.rate:g} Hz; drawn: {len(latency_ms)}; '
          f'snapshots received: {snapshots} (push period {args.push_period:g} s)')
    for q in (50, 95, 99):
        print(f'estimate -> screen p{q}: {np.percentile(latency_ms, q):.0f} ms')
    print(f'estimate -> screen max: {latency_ms.max():.0f} ms')
    for name, fit in layouts.items():
        print(f'{name}: horizontal overflow {fit["overflow_x"]} px, smallest button '
              f'{fit["smallest_button_px"]:.0f} px, all buttons on the first screen: '
              f'{fit["buttons_in_first_screen"]}')
    print(f'screenshots in {RESULTS}/cab_display_1024x600_*.png; display node exit {code}')
    return 0 if code == 0 else 1


if __name__ == '__main__':
    raise SystemExit(main())
