"""Online removal of the accelerometer's cross-axis coupling (lateral <- vertical).

The lateral and the vertical axis of the 2-axis MEMS accelerometer (report section 2.2,
Figure 2.2; section 1.4.3) share one chip, so the lateral channel also reads a small share
c of the vertical acceleration (cross-axis sensitivity, typically 1-3 %). The wheel's
vertical acceleration is tens of m/s^2 at its 10-20 Hz bounce (Figure 1.4), so c of it is
as large as the steering term the compensation needs, and a phase lead on the lateral
acceleration (``steering.lead_response_hz``) amplifies it further.

Steering and body motion lie below a few Hz, the bounce well above, so c is the regression
coefficient of the band-passed lateral on the band-passed vertical acceleration (band
[``low_hz``, ``high_hz``], each a difference of two Butterworth low-passes), from
exponentially forgetting sums (time constant ``time_constant_s``) updated every
``period`` samples at absolute indices, as the steering regression is. The output is the
lateral acceleration minus c times the vertical one high-passed at ``low_hz`` (so the
gravity and body-heave part of the vertical channel is not subtracted, while the bounce
is, at close to unit gain: the band-pass would leave a share of it).
"""

import numpy as np

from friction_sensing.butterworth import ButterworthConfig, ButterworthLowPass
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.sample_quality import LastGoodHold


class CrossAxisCanceller:
    """Streaming estimate and removal of c * vertical from the lateral acceleration."""

    def __init__(
        self,
        low_hz: float,
        high_hz: float,
        time_constant_s: float,
        period: int,
        sample_rate_hz: float,
    ) -> None:
        def band() -> tuple[ButterworthLowPass, ButterworthLowPass]:
            return (
                ButterworthLowPass(ButterworthConfig(2, high_hz), sample_rate_hz),
                ButterworthLowPass(ButterworthConfig(2, low_hz), sample_rate_hz),
            )

        self._lateral_band = band()
        self._vertical_band = band()
        self._vertical_hold = LastGoodHold()
        self._period = period
        self._sums = ExponentialSum(
            forgetting_factor(time_constant_s, sample_rate_hz / period), 2
        )
        self._coefficient = LastGoodHold()
        self._index = 0

    def process(
        self,
        lateral: np.ndarray,
        vertical: np.ndarray,
        lateral_good: np.ndarray,
        vertical_good: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(lateral - c * high-passed vertical, c per sample) for one batch."""
        lat = _band_pass(self._lateral_band, lateral, lateral_good)[0]
        ver, vertical_slow = _band_pass(self._vertical_band, vertical, vertical_good)
        high_passed = self._vertical_hold.process(vertical, vertical_good) - vertical_slow
        n = lateral.shape[0]
        updates = np.flatnonzero((self._index + np.arange(n)) % self._period == 0)
        coefficient = np.full(n, np.nan)
        if updates.size:
            both = lateral_good[updates] & vertical_good[updates]
            v, lt = ver[updates] * both, lat[updates] * both
            sums = self._sums.process(np.stack((v * v, v * lt)))
            positive = sums[0] > 0.0
            coefficient[updates] = np.where(
                positive, sums[1] / np.where(positive, sums[0], 1.0), 0.0
            )
        coefficient = self._coefficient.process(coefficient, np.isfinite(coefficient))
        self._index += n
        return lateral - coefficient * high_passed, coefficient


def _band_pass(
    filters: tuple[ButterworthLowPass, ButterworthLowPass], x: np.ndarray, good: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(band-passed ``x``, its low-passed part); bad samples hold the last good value."""
    high, low = filters
    slow = low.process(x, good)
    return high.process(x, good) - slow, slow
