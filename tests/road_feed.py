"""What the sensors would say on a road, published from a test until it stops.

The friction estimate, the change detector's decision, RoadWatch's temperatures and the
wheel's speed, all stamped now, every `period_s` on a thread of its own; a test changes
the road (`mu`, `low`, `pavement_c`) while it runs, or silences one input. A GNSS fix
is published too while `fix` holds a (latitude, longitude).
"""

from __future__ import annotations

import threading

from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import NavSatFix, NavSatStatus, Temperature
from std_msgs.msg import Header

from applicator_control.qos import DECISION_QOS, ESTIMATE_QOS
from friction_msgs.msg import FrictionDecision, FrictionEstimate, WheelSamples
from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW

from topic_probe import TopicProbe

ICE_MU = 0.15
COLD_C = -12.2  # 10 °F
SPEED_MPS = 13.4  # 30 mph


class RoadFeed:
    """Publishes a road through `probe`; a context manager (stops on exit)."""

    def __init__(self, probe: TopicProbe, period_s: float = 0.05) -> None:
        self.mu, self.low, self.pavement_c, self.air_c = ICE_MU, True, COLD_C, -8.0
        self.speed_mps = SPEED_MPS
        self.rule = (MU_ON_BELOW, MU_OFF_AT)
        """The (mu_on_below, mu_off_at) the decisions say they were taken by."""
        self.fix: tuple[float, float] | None = None
        self.silent: set[str] = set()
        """Inputs not published: 'estimate', 'decision', 'temperature'."""
        self._probe, self._period = probe, period_s
        self._pubs = {
            'estimate': probe.publisher('/friction/estimate', FrictionEstimate, ESTIMATE_QOS),
            'decision': probe.publisher('/friction/decision', FrictionDecision, DECISION_QOS),
            'pavement': probe.publisher('/roadwatch/pavement_temperature', Temperature,
                                        qos_profile_sensor_data),
            'air': probe.publisher('/roadwatch/air_temperature', Temperature,
                                   qos_profile_sensor_data),
            'samples': probe.publisher('/friction_wheel/samples', WheelSamples,
                                       qos_profile_sensor_data),
            'fix': probe.publisher('/gnss/fix', NavSatFix, qos_profile_sensor_data),
        }
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self.published = 0
        self.last_stamp = 0.0
        """Acquisition time (s, epoch) of the newest estimate's last sample."""

    def wait_for_subscribers(self, topics: tuple[str, ...], timeout: float = 20.0) -> bool:
        return self._probe.wait_for(
            lambda: all(self._pubs[t].get_subscription_count() > 0 for t in topics), timeout)

    def _run(self) -> None:
        clock = self._probe.node.get_clock()
        crossed = clock.now().to_msg()
        was_low = self.low
        while not self._stop.wait(self._period):
            now = clock.now()
            stamp = now.to_msg()
            if self.low != was_low:
                crossed, was_low = stamp, self.low
            if 'decision' not in self.silent:
                self._pubs['decision'].publish(FrictionDecision(
                    header=Header(stamp=stamp), change_stamp=crossed, mu_level=self.mu,
                    mu_on_below=self.rule[0], mu_off_at=self.rule[1],
                    decision=FrictionDecision.DECISION_LOW if self.low
                    else FrictionDecision.DECISION_HIGH))
            if 'estimate' not in self.silent:
                estimate = FrictionEstimate(
                    header=Header(stamp=stamp), mu=[self.mu] * 20, valid=[True] * 20,
                    sample_rate=400.0, speed=[self.speed_mps] * 20)
                self._pubs['estimate'].publish(estimate)
                self._pubs['samples'].publish(WheelSamples(
                    header=Header(stamp=stamp), sample_rate=400.0,
                    speed=[self.speed_mps] * 20))
                self.last_stamp = now.nanoseconds * 1e-9 + 19 / 400.0
            if 'temperature' not in self.silent:
                for which, celsius in (('pavement', self.pavement_c), ('air', self.air_c)):
                    self._pubs[which].publish(Temperature(header=Header(stamp=stamp),
                                                          temperature=celsius))
            if self.fix is not None:
                fix = NavSatFix(header=Header(stamp=stamp), latitude=self.fix[0],
                                longitude=self.fix[1])
                fix.status.status = NavSatStatus.STATUS_FIX
                self._pubs['fix'].publish(fix)
            self.published += 1

    def __enter__(self) -> RoadFeed:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
