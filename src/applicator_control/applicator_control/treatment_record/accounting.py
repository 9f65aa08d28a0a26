"""The shift's running totals: road driven, lane-miles treated and pounds by material."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from applicator_control.treatment_record.segmenter import SegmentRecord
from snowplow_runtime.units import METRES_PER_MILE


@dataclass
class MaterialAccount:
    """Sums of the finished segments of a shift (a restarted logger starts from the file)."""

    segments: int = 0
    distance_m: float = 0.0
    treated_m: float = 0.0
    time_on_s: float = 0.0
    pounds: dict[str, float] = field(default_factory=dict)  # by material

    def add(self, record: SegmentRecord) -> None:
        """Count one finished segment."""
        self.segments += 1
        self.distance_m += record.length_m
        self.treated_m += record.treated_m
        self.time_on_s += record.time_on_s
        if record.material:
            self.pounds[record.material] = \
                self.pounds.get(record.material, 0.0) + record.material_lb

    def add_all(self, records: Iterable[SegmentRecord]) -> MaterialAccount:
        for record in records:
            self.add(record)
        return self

    @property
    def total_lb(self) -> float:
        return float(sum(self.pounds.values()))

    @property
    def lane_miles_treated(self) -> float:
        return self.treated_m / METRES_PER_MILE  # the truck's lane
