"""A synthetic dry-to-ice drive for the pipeline tests (not a physical simulation)."""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, sosfilt

FS = 400.0


def drive(seconds: float, step_s: float, seed: int, speed: float = 15.0, *,
          flagged: bool = False) -> dict[str, np.ndarray]:
    """Dry (mu 0.8) to icy (mu 0.3) at ``step_s`` with vibration, steering and noise.

    ``flagged`` adds per-sample flags: NaN force marked non-finite (2), an informational
    dropout (4) and an uncompensated stretch (8).
    """
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    mu = np.where(t < step_s, 0.8, 0.3)
    vibration = sosfilt(butter(2, [5, 20], 'band', fs=FS, output='sos'), rng.standard_normal(n))
    vibration /= vibration.std()
    steer = sosfilt(butter(2, [0.05, 0.5], 'band', fs=FS, output='sos'), rng.standard_normal(n))
    steer /= steer.std()
    force = 1500.0 * mu * (1 - 0.1 * vibration) + 60.0 * steer + 20 * rng.standard_normal(n)
    run = {
        'lateral_force_n': force,
        'lateral_accel_mps2': steer + 0.05 * rng.standard_normal(n),
        'vertical_accel_mps2': -3.0 * vibration if flagged else 9.81 + 3.0 * vibration,
        'speed_mps': np.full(n, speed),
    }
    if flagged:
        flags = np.zeros(n, np.uint8)
        flags[1000:1010] = 2
        force[1000:1010] = np.nan
        flags[1500:1520] = 4  # informational
        flags[2600:2640] = 8  # uncompensated upstream
        run['flags'] = flags
    return run
