"""Plot of one contact-patch fit in the style of Fig. 8.3 (PNG through the Agg backend)."""

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from piezo_analysis.errors import PiezoAnalysisError
from piezo_analysis.patch_analysis import PatchResult


def plot_patch_fit(result: PatchResult, path: str | Path, title: str = "") -> Path:
    """Developed voltage, fitted f(x) + g(x) and f(x) against position; returns the path.

    Raises PiezoAnalysisError for a result without curves (a failed patch).
    """
    if result.curves is None:
        raise PiezoAnalysisError(f"result has no fitted curves to plot ({result.status.value})")
    curves = result.curves
    figure = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    axes.plot(curves.x_m, curves.developed_v, ".", markersize=3, label="piezo data")
    axes.plot(curves.x_m, curves.fitted_v, "-", linewidth=1.5, label="fitted f(x) + g(x)")
    axes.plot(curves.x_m, curves.vertical_v, "--", linewidth=1.0, label="zero-slip f(x)")
    axes.set_xlabel("Length along contact patch (m)")
    axes.set_ylabel("Voltage (V)")
    sliding = ", whole patch sliding" if result.whole_patch_sliding else ""
    summary = (f"alpha = {result.alpha_v_per_m:.4g}, beta = {result.beta:.4g}, "
               f"slip = {result.slip_angle_deg:.2f} deg{sliding}")
    axes.set_title(f"{title}\n{summary}" if title else summary, fontsize=9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, format="png", dpi=100)
    return path
