"""The in-cab display in a real headless Chromium, against the running graph.

The installed relay, controller and cab_display_node, fed a cold icy road from the test:
the page shows what was published, its buttons reach the controller and change what the
relay does, a manual blast ends by itself, another truck's report near the truck is
shown and treated, and stale data and a lost connection are shown.
The page is saved (cab_display.png and, with a fleet hint, cab_display_fleet_hint.png)
in the test's temporary directory; with SNOWPLOW_RENEW_FIGURES=1 in docs/figures, where
the README's picture comes from.
"""

from __future__ import annotations

import os
from pathlib import Path
import re
import socket
import time

import pytest
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait
from sensor_msgs.msg import JointState

from applicator_control.fleet_link_node import hint_message
from applicator_control.qos import HINT_QOS, STATE_QOS
from friction_msgs.msg import ApplicatorState, TreatmentSegment

from cab_browser import chromium, free_port
from fleet_helpers import fleet_segment
from node_processes import INSTALL, WORKSPACE, finish, interrupt, start
from road_feed import RoadFeed
from topic_probe import TopicProbe

FIGURES = WORKSPACE / 'docs' / 'figures'
CONFIG = INSTALL / 'applicator_control' / 'share' / 'applicator_control' / 'config' / \
    'cab_display.yaml'
BLAST_S = 2.0


def save_screenshot(driver, name: str, tmp_path: Path) -> None:
    """The page as `name`, in docs/figures with SNOWPLOW_RENEW_FIGURES=1, else in tmp_path."""
    folder = FIGURES if os.environ.get('SNOWPLOW_RENEW_FIGURES') == '1' else tmp_path
    folder.mkdir(parents=True, exist_ok=True)
    assert driver.save_screenshot(str(folder / name))
    assert (folder / name).stat().st_size > 10_000, 'the screenshot is blank'


class Cab:
    """The graph, the road and the page."""

    def __init__(self, probe: TopicProbe, road: RoadFeed, driver, display) -> None:
        self.probe, self.road, self.driver, self.display = probe, road, driver, display

    def text(self, element_id: str) -> str:
        return self.driver.find_element(By.ID, element_id).text

    def classes(self, element_id: str) -> str:
        return self.driver.find_element(By.ID, element_id).get_attribute('class')

    def shows(self, predicate, timeout: float = 10.0) -> bool:
        try:
            WebDriverWait(self.driver, timeout, poll_frequency=0.05).until(
                lambda _: predicate())
        except TimeoutException:
            return False
        return True

    def relay_on(self) -> bool:
        states = self.probe.messages('/applicator/state')
        return bool(states) and states[-1].applicator_on

    def press(self, button_id: str) -> None:
        self.driver.find_element(By.ID, button_id).click()


@pytest.fixture(scope='module')
def cab(tmp_path_factory):
    state_file = tmp_path_factory.mktemp('cab') / 'controller_mode.json'
    port = free_port()
    with TopicProbe('cab_probe') as probe:
        probe.record('/applicator/state', ApplicatorState, STATE_QOS)
        nodes = [
            start('applicator_control', 'relay_node', '--ros-args', '-p', 'watchdog_s:=1.0',
                  '-p', 'state_period_s:=0.05'),
            start('applicator_control', 'controller_node', '--ros-args',
                  '-p', 'mode:=automatic', '-p', f'mode_state_file:={state_file}',
                  '-p', f'manual_blast_s:={BLAST_S}', '-p', 'fleet_hint_max_age_s:=600.0'),
        ]
        display = start('applicator_control', 'cab_display_node', '--ros-args',
                        '--params-file', str(CONFIG), '-p', f'port:={port}')
        nodes.append(display)
        try:
            with RoadFeed(probe) as road, chromium() as driver:
                assert road.wait_for_subscribers(('estimate', 'decision', 'pavement'))
                cab = Cab(probe, road, driver, display)
                assert probe.wait_for(lambda: display.poll() is not None or _listening(port),
                                      20), display.output()
                driver.get(f'http://127.0.0.1:{port}/')
                yield cab
        finally:
            for node in nodes:
                if node.poll() is None:
                    code, output = interrupt(node)
                    assert code == 0, output
                else:
                    finish(node)


def _listening(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(('127.0.0.1', port)) == 0


def test_the_page_shows_what_the_graph_published(cab, tmp_path):
    assert cab.shows(lambda: cab.text('mu') == '0.15'), cab.text('mu')
    assert 'band-red' in cab.classes('friction-card')
    assert cab.shows(lambda: cab.text('pavement') == '10 °F')
    assert cab.text('air') == '18 °F' and cab.text('speed') == '30 mph'
    assert cab.text('decision') == 'LOW FRICTION'
    assert cab.shows(lambda: cab.text('mode') == 'AUTOMATIC')
    assert cab.shows(lambda: cab.text('applicator') == 'SPREADING' and cab.relay_on())
    assert cab.shows(lambda: cab.text('spot').startswith('treating: '))
    assert cab.text('material') == '—', 'no treatment record in this graph'
    assert 'active' in cab.classes('btn-automatic')
    assert cab.driver.execute_script('return window.cabSnapshots') >= 5
    save_screenshot(cab.driver, 'cab_display.png', tmp_path)


def test_the_material_of_the_shift_is_shown_once_a_node_publishes_it(cab):
    """The treatment record's totals pair names with amounts; any message type that does
    (here sensor_msgs/JointState: `name` with `position`) is shown."""
    totals = cab.probe.publisher('/treatment/material', JointState, STATE_QOS)
    totals.publish(JointState(name=['winter_sand', 'salt_brine_prewet'], position=[12.5, 3.0]))
    assert cab.shows(lambda: cab.text('material') == 'winter sand: 12.5, salt brine prewet: 3.0')


def test_advisory_pressed_on_the_page_keeps_the_relay_off_on_ice(cab):
    assert cab.shows(cab.relay_on)
    cab.press('btn-advisory')
    assert cab.shows(lambda: cab.text('mode') == 'ADVISORY')
    assert cab.shows(lambda: not cab.relay_on(), 2)
    assert cab.text('advice').startswith('WOULD TREAT HERE')
    assert cab.text('reply').startswith('✔ mode automatic -> advisory')
    assert not cab.shows(cab.relay_on, 1.5), 'advisory: the relay stays OFF on ice'
    assert cab.text('applicator') == 'off'


def test_a_manual_blast_from_the_page_ends_by_itself(cab):
    cab.road.mu, cab.road.low = 0.9, False
    assert cab.shows(lambda: 'band-green' in cab.classes('friction-card'))
    cab.press('btn-blast')
    assert cab.shows(lambda: cab.relay_on() and cab.text('applicator') == 'SPREADING', 3)
    assert cab.shows(lambda: cab.text('btn-blast').startswith('BLAST ')
                     and cab.text('btn-blast').endswith(' s'), 2)
    assert cab.shows(lambda: not cab.relay_on() and cab.text('applicator') == 'off',
                     BLAST_S + 1.5), 'the blast ends by itself'
    assert cab.text('btn-blast') == 'BLAST'


def test_a_fleet_hint_near_the_truck_is_shown_and_treated(cab, tmp_path):
    """Another truck's low-friction report 30 s old where the truck is, on a road its
    own wheel finds dry: the page names the truck, the age and the distance, and says it
    is treating; with the fix gone the hint and the spreading end."""
    cab.press('btn-automatic')
    assert cab.shows(lambda: cab.text('mode') == 'AUTOMATIC')
    cab.road.mu, cab.road.low = 0.9, False
    assert cab.shows(lambda: not cab.relay_on() and cab.text('hint') == 'no fleet hint')
    report = fleet_segment('plow-9', 1, time.time() - 30.0, mu=0.2)
    hints = cab.probe.publisher('/fleet/low_friction_ahead', TreatmentSegment, HINT_QOS)
    cab.road.fix = report.latitude[2], report.longitude[2]
    try:
        assert cab.probe.wait_for(lambda: hints.get_subscription_count() > 0, 10)
        hints.publish(hint_message(report))
        said = re.compile(r'^TREATING FLEET HINT: plow-9 found low friction (\d+) s ago, '
                          r'0 m from here$')
        assert cab.shows(lambda: said.match(cab.text('hint')) and cab.relay_on()), \
            cab.text('hint')
        assert 30 <= int(said.match(cab.text('hint'))[1]) < 60
        assert 'active' in cab.classes('hint')
        # the hint reads TREATING from the scheduled ON, the reason from the ON edge on:
        # the page may show the edge one snapshot after the relay reported it
        assert cab.shows(lambda: cab.text('advice').startswith(
            'spot treatment: fleet hint from truck plow-9'), 5), cab.text('advice')
        save_screenshot(cab.driver, 'cab_display_fleet_hint.png', tmp_path)
    finally:
        cab.road.fix = None
    assert cab.shows(lambda: cab.text('hint') == 'no fleet hint' and not cab.relay_on(), 5)


def test_stale_data_is_shown(cab):
    assert cab.text('banner') == ''
    cab.road.silent.add('estimate')
    try:
        assert cab.shows(lambda: 'DATA STALE' in cab.text('banner'), 5)
        assert 'old' in cab.classes('mu')
        assert cab.shows(lambda: 'friction data stale' in cab.text('faults'), 2)
        assert cab.shows(lambda: 'friction estimate' in cab.text('faults'), 3), \
            'the controller reports the missing estimate on /diagnostics'
    finally:
        cab.road.silent.clear()
    assert cab.shows(lambda: cab.text('banner') == '' and 'old' not in cab.classes('mu'), 5)


FITS = """
const root = document.documentElement;
const buttons = [...document.querySelectorAll('button')].map((b) => b.getBoundingClientRect());
return [root.scrollWidth - root.clientWidth,
        Math.min(...buttons.map((r) => Math.min(r.width, r.height)))];
"""


def test_the_page_fits_a_small_screen_at_200_percent_and_has_a_day_theme(cab):
    with chromium(zoom=2.0) as zoomed:
        zoomed.get(cab.driver.current_url)
        WebDriverWait(zoomed, 10).until(
            lambda d: d.execute_script('return window.cabSnapshots') > 0)
        overflow, smallest = zoomed.execute_script(FITS)
    assert overflow <= 0, 'no sideways scrolling at 200 % on 1024x600'
    assert smallest >= 44, 'buttons stay large enough for a gloved finger'
    cab.press('btn-theme')
    assert cab.driver.execute_script('return document.documentElement.dataset.theme') == 'day'
    assert cab.text('btn-theme') == 'NIGHT'
    cab.press('btn-theme')


def test_a_lost_connection_is_shown(cab):
    code, output = interrupt(cab.display)
    assert code == 0, output
    assert cab.shows(lambda: 'CONNECTION LOST' in cab.text('banner'), 3)
