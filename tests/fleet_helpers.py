"""Segment messages for the fleet tests: a made-up drive along the simulated route."""

from __future__ import annotations

from applicator_control.fleet.segment_codec import FleetSegment
from applicator_control.fleet_link_node import hint_message
from applicator_control.treatment_record.simulated_drive import SimulatedRoute


def fleet_segment(truck: str, seq: int, end_time: float, mu: float = 0.5,
                  agency: str = 'district', shift: str = 'shift_2026-12-21',
                  offset_m: float = 0.0) -> FleetSegment:
    """The `seq`-th 10 m segment of a truck driving the simulated route."""
    route = SimulatedRoute()
    d0 = offset_m + 10.0 * (seq - 1) % route.length_m
    path = [route.position(d0 + 2.5 * i) for i in range(5)]
    return FleetSegment(
        agency=agency, truck=truck, shift=shift, seq=seq, segment_id=seq,
        start_time=end_time - 1.0, end_time=end_time, start_distance=d0, length=10.0,
        speed=10.0, latitude=tuple(p[0] for p in path), longitude=tuple(p[1] for p in path),
        mu_mean=mu, mu_min=mu - 0.05, mu_valid_share=1.0, decision=1,
        pavement_temperature=-4.0, air_temperature=-6.0, applicator_on=False, time_on=0.0,
        treated_length=0.0, material='', rate_lb_per_lane_mile=0.0, material_placed=0.0,
        flags=0)


def segment_message(seq: int, end_time: float, mu: float = 0.5):
    """A treatment/segment message as the logger publishes it."""
    msg = hint_message(fleet_segment('x', seq, end_time, mu))
    msg.shift = 'shift_2026-12-21'
    return msg
