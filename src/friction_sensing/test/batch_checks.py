"""The streaming stages' batch-split check, shared by their tests."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np


def assert_split_invariant(make_stage: Callable[[], Any], inputs: Sequence[np.ndarray],
                           cuts: Sequence[int], rtol: float = 1e-9) -> None:
    """A stage fed the inputs in batches cut at `cuts` gives what one batch gives.

    Every output field must agree to `rtol`, and to `rtol` of the field's largest value
    near zero (a field such as an adaptive bias passes through zero).
    """
    whole = make_stage().process(*inputs)
    stage = make_stage()
    parts = [stage.process(*batch)
             for batch in zip(*(np.split(x, cuts) for x in inputs), strict=True)]
    for k, field in enumerate(whole):
        joined = np.concatenate([p[k] for p in parts])
        np.testing.assert_allclose(joined, field, rtol=rtol,
                                   atol=rtol * np.nanmax(np.abs(field), initial=0.0))
