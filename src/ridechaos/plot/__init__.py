"""Figures, drawn from result datasets (never the other way round)."""

import matplotlib

# fixed ids in SVG files: the same run writes the same bytes
matplotlib.rcParams["svg.hashsalt"] = "ridechaos"

from ridechaos.plot._bifurcation import CLASS_COLORS, plot_bifurcation  # noqa: E402
from ridechaos.plot._branch import plot_branch  # noqa: E402
from ridechaos.plot._four_panel import plot_four_panel  # noqa: E402
from ridechaos.plot._history import plot_history, save_figure  # noqa: E402
from ridechaos.plot._maps import plot_advice, plot_chaos_map  # noqa: E402

__all__ = ["plot_history", "plot_bifurcation", "plot_four_panel", "save_figure", "CLASS_COLORS",
           "plot_chaos_map", "plot_advice", "plot_branch"]
