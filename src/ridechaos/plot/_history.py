"""Time-history figure of one run."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ridechaos.io._files import atomic_path  # noqa: E402

_LABELS = {
    "x_b": ("body heave $x_b$", "mm", 1e3),
    "theta": (r"pitch $\theta$", "mrad", 1e3),
    "x_f": ("front wheel $x_f$", "mm", 1e3),
    "x_r": ("rear wheel $x_r$", "mm", 1e3),
}


def plot_history(history, title: str | None = None, last: float | None = None):
    """Four panels (``x_b, theta, x_f, x_r``) against time, with the section samples marked.

    Parameters
    ----------
    history : xarray.Dataset
        The result of :func:`ridechaos.simulate_history`.
    last : float, optional
        Show only the last ``last`` seconds (default: the whole run).

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = history["time"].values
    keep = np.ones_like(t, dtype=bool) if last is None else t >= t[-1] - last
    ts = history["section_time"].values
    keep_s = np.ones_like(ts, dtype=bool) if last is None else ts >= t[-1] - last
    speed_kmh = history["speed"].values * 3.6
    fig, axes = plt.subplots(5, 1, figsize=(9, 9.5), sharex=True,
                             gridspec_kw={"height_ratios": [2, 2, 2, 2, 1]})  # fmt: skip
    for ax, name in zip(axes, _LABELS, strict=False):
        label, unit, scale = _LABELS[name]
        ax.plot(t[keep], history["state"].sel(variable=name).values[keep] * scale, lw=0.7,
                color="C0")  # fmt: skip
        ax.plot(ts[keep_s], history["section"].sel(variable=name).values[keep_s] * scale, ".",
                ms=3, color="C3", label="hump start (section)")  # fmt: skip
        ax.set_ylabel(f"{label}\n[{unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[4].plot(t[keep], speed_kmh[keep], color="k", lw=1)
    axes[4].set_ylabel("speed\n[km/h]")
    axes[4].set_xlabel("time t [s]")
    axes[4].grid(alpha=0.3)
    fig.suptitle(title or "ridechaos time history")
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | os.PathLike, formats=("png",)) -> list[Path]:
    """Save ``fig`` as ``path`` with each suffix in ``formats``; close it; return the paths."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for fmt in formats:
        target = path.with_suffix("." + fmt)
        # no creation date in the file: the same run gives the same bytes
        meta = {"Date": None} if fmt in ("svg", "pdf") else None
        with atomic_path(target) as tmp:
            fig.savefig(tmp, dpi=130, metadata=meta, format=fmt)
        out.append(target)
    plt.close(fig)
    return out
