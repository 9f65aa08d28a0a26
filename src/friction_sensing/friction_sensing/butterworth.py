"""Butterworth low-pass baseline filter (report section 1.4.1, Figure 1.5)."""

from dataclasses import dataclass

import numpy as np

from friction_sensing.linear_filters import StreamingFilter, butterworth_sos
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.validation import require_below_nyquist, require_int, require_positive


@dataclass(frozen=True)
class ButterworthConfig:
    """Order and cut-off of the low-pass; the report's baseline is 2nd order at 1 Hz."""

    order: int = 2
    cutoff_hz: float = 1.0

    def __post_init__(self) -> None:
        require_int('butterworth.order', self.order, minimum=1)
        require_positive('butterworth.cutoff_hz', self.cutoff_hz)


class ButterworthLowPass:
    """Streaming Butterworth low-pass in second-order sections with carried state.

    Bad samples (flagged, NaN, saturated) are replaced by the last good input before
    filtering. The state is initialised to the steady state of the first good sample, so
    there is no start-up transient; before it the output is 0.
    """

    def __init__(self, config: ButterworthConfig, sample_rate_hz: float) -> None:
        require_below_nyquist('butterworth.cutoff_hz', config.cutoff_hz, sample_rate_hz)
        self._filter = StreamingFilter.from_sos(
            butterworth_sos(config.order, config.cutoff_hz, sample_rate_hz)
        )
        self._started = False
        self._hold = LastGoodHold()

    def process(self, x: np.ndarray, good: np.ndarray | None = None) -> np.ndarray:
        """Filter one batch; ``good`` optionally marks the usable samples."""
        x = as_batch('x', x)
        ok = good_samples(x, good)
        held = self._hold.process(x, ok)
        if self._started:
            return self._filter.process(held[None, :])[0]
        out = np.zeros_like(held)
        if ok.any():
            first = int(np.argmax(ok))
            self._filter.hold_steady(held[first:first + 1])
            self._started = True
            out[first:] = self._filter.process(held[None, first:])[0]
        return out
