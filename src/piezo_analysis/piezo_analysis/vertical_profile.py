"""Zero-slip (vertical force) profile f(x), a 10th-order polynomial (report section 7.3.1).

f is fitted to the developed voltage of zero-slip contact patches (equation printed as
"(5.4)" in section 7.3.1). The report fits in x [m]; here the fit is in the normalised
position u = x / (2a) through numpy's scaled-domain Polynomial.fit. Both are the same
curve when patch lengths agree; the normalised form is well conditioned (the report's
coefficients reach 1e15) and follows a patch whose length differs slightly from that of
the reference instead of extrapolating the polynomial past its end.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from piezo_analysis.errors import ReferenceProfileError

DEFAULT_ORDER = 10
"""Order of the polynomial of section 7.3.1."""


@dataclass(frozen=True)
class ZeroSlipProfile:
    """f(u), u = x / 2a, fitted to zero-slip developed voltage."""

    polynomial: Polynomial
    """Polynomial in u on the domain [0, 1]."""
    contact_length_m: float
    """Mean patch length 2a of the reference patches [m] (for reports only)."""

    def __call__(self, x: ArrayLike, two_a: float) -> NDArray[np.float64]:
        """f at positions x [m] of a patch of length two_a [m]."""
        return self.polynomial(np.asarray(x, dtype=float) / two_a)


@dataclass(frozen=True)
class ProfileSamples:
    """Developed voltage of one contact patch against position."""

    x_m: NDArray[np.float64]
    developed_v: NDArray[np.float64]
    contact_length_m: float


def fit_zero_slip_profile(patches: Sequence[ProfileSamples],
                          order: int = DEFAULT_ORDER) -> ZeroSlipProfile:
    """Least-squares polynomial of the given order through all zero-slip patches.

    Raises ReferenceProfileError when there are too few finite samples.
    """
    if not patches:
        raise ReferenceProfileError("no zero-slip contact patch to fit f(x) to")
    u = np.concatenate([p.x_m / p.contact_length_m for p in patches])
    v = np.concatenate([p.developed_v for p in patches])
    finite = np.isfinite(u) & np.isfinite(v)
    if np.count_nonzero(finite) <= 2 * order:
        raise ReferenceProfileError(
            f"{np.count_nonzero(finite)} finite samples are too few for an order-{order} fit")
    polynomial = Polynomial.fit(u[finite], v[finite], order, domain=[0.0, 1.0])
    length = float(np.mean([p.contact_length_m for p in patches]))
    return ZeroSlipProfile(polynomial=polynomial, contact_length_m=length)
