"""Plots in the style of report Fig. 1.3 (raw force and its Hann-window arithmetic mean,
4 s of dry asphalt then 4 s of ice at 30 mph) and Fig. 1.4 (FFT spectrum on dry asphalt).

Usage: python bench/plot_force_signal.py FIG13.png [--spectrum FIG14.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.wheel_simulator import simulate

HANN_SAMPLES = 200  # 0.5 s arithmetic mean with a Hann weighting (§1.4.2)


def hann_mean(x: np.ndarray, m: int) -> np.ndarray:
    """Causal Hann-weighted moving average (zero-padded start)."""
    w = np.hanning(m + 2)[1:-1]
    return np.convolve(x, w / w.sum())[: len(x)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("output", type=Path, help="PNG for the Fig. 1.3 style plot")
    parser.add_argument("--spectrum", type=Path, help="PNG for the Fig. 1.4 style spectrum")
    parser.add_argument("--seed", type=int, default=None)
    args = parser.parse_args(argv)

    scenario = load_scenario(resolve_scenario("dry_ice_dry_30mph"))
    batch = simulate(scenario, seed=args.seed)
    fs = scenario.sample_rate_hz
    ice_start = int(np.argmax(batch.mu_true < 0.5 * (batch.mu_true.max() + batch.mu_true.min())))
    window = slice(ice_start - int(4 * fs), ice_start + int(4 * fs))
    t = batch.time_s[window] - batch.time_s[window][0]
    force = batch.lateral_force_n
    mean = hann_mean(force, HANN_SAMPLES)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.plot(t, force[window], lw=0.5, color="0.55", label="load cell force (raw)")
    ax.plot(t, mean[window], lw=2.0, color="k", label=f"AM filter, Hann {HANN_SAMPLES} samples")
    ax.axvline(4.0, color="tab:blue", ls="--", lw=1, label="dry asphalt -> ice")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("lateral force [N]")
    ax.set_title("Typical force signal (simulated, 30 mph): dry asphalt then ice")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")

    spectrum_path = args.spectrum or args.output.with_name(args.output.stem + "_spectrum.png")
    dry = force[int(2 * fs): ice_start - int(fs)]
    dry = dry - dry.mean()
    freq = np.fft.rfftfreq(len(dry), 1.0 / fs)
    magnitude = np.abs(np.fft.rfft(dry * np.hanning(len(dry)))) * 2 / len(dry)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(freq, magnitude, lw=0.7, color="k")
    ax.axvspan(10, 20, color="tab:orange", alpha=0.2, label="10-20 Hz")
    ax.set_xlim(0, 100)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|F| [N]")
    ax.set_title("FFT spectrum of the force on dry asphalt (simulated, 30 mph)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(spectrum_path, dpi=120)
    print(f"wrote {spectrum_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
