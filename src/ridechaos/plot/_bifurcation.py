"""Bifurcation diagrams: the section of x_b, theta, x_f, x_r against speed, with the largest
Lyapunov exponent beneath and the motion classes shaded."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from ridechaos.analysis import merge_classes, regions  # noqa: E402

PANELS = (("x_b", "body heave $x_b$ [mm]", 1e3), ("theta", r"pitch $\theta$ [mrad]", 1e3),
          ("x_f", "front wheel $x_f$ [mm]", 1e3), ("x_r", "rear wheel $x_r$ [mm]", 1e3))  # fmt: skip
CLASS_COLORS = {
    "periodic": "#cfe8cf", "quasi-periodic": "#cfdcf5", "chaotic": "#f6c9c9",
    "transient": "#f3e3b5", "undetermined": "#e2e2e2", "diverged": "#444444",
}  # fmt: skip


def _shade(ax, speeds_kmh, classes):
    for r in regions(speeds_kmh, merge_classes(classes)):
        lo, hi = sorted((r["from_kmh"], r["to_kmh"]))
        step = np.median(np.abs(np.diff(speeds_kmh))) if len(speeds_kmh) > 1 else 1.0
        ax.axvspan(lo - step / 2, hi + step / 2, color=CLASS_COLORS.get(r["class"], "#eee"),
                   lw=0, zorder=0)  # fmt: skip


SAVE_DPI = 130  # the resolution figures are written at (``save_figure``)


def _points_as_pixels(fig, ax, speed, values):
    """Every (speed, sample) point of a sweep as a dark pixel: the points are counted into
    one bin per pixel of the axes and drawn as one image (7,001 speeds x 300 samples is 2.1
    million points; drawn as markers they took most of a figure's writing time, and the SVG
    carried them all)."""
    x = np.repeat(speed, values.shape[1])
    y = values.ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    if not np.any(ok):
        return
    x, y = x[ok], y[ok]
    x0, x1 = float(np.min(x)), float(np.max(x))
    y0, y1 = float(np.min(y)), float(np.max(y))
    # the margins matplotlib's autoscaling would give (5 %), and a flat section some height
    dx = (x1 - x0) * 0.05 or 0.5
    dy = (y1 - y0) * 0.05 or max(abs(y0) * 0.05, 1e-3)
    xlim, ylim = (x0 - dx, x1 + dx), (y0 - dy, y1 + dy)
    box = ax.get_position()
    w, h = fig.get_size_inches()
    nx = max(1, int(round(box.width * w * SAVE_DPI)))
    ny = max(1, int(round(box.height * h * SAVE_DPI)))
    counts, _, _ = np.histogram2d(x, y, bins=(nx, ny), range=(xlim, ylim))
    rgba = np.zeros((ny, nx, 4))
    rgba[..., 3] = 1.0 - 0.4 ** counts.T  # n black markers of alpha 0.6 on one pixel
    ax.imshow(rgba, origin="lower", extent=(*xlim, *ylim), aspect="auto",
              interpolation="nearest", zorder=2)  # fmt: skip
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)


def plot_bifurcation(ds, title: str | None = None, figure_label: str | None = None):
    """The 2 x 2 bifurcation diagram of a sweep, with the exponent panel when the sweep has one.

    ``ds`` is a classified constant-speed sweep (``constant_sweep``) or a pass
    (``pass_sweep``: the section at each hump start against the speed at that instant).
    """
    is_pass = "section_speed_kmh" in ds
    has_lle = "lle" in ds
    fig = plt.figure(figsize=(11, 9.5 if has_lle else 7.5))
    grid = fig.add_gridspec(3 if has_lle else 2, 2, height_ratios=[1, 1, 0.8][: 3 if has_lle else 2])
    if is_pass:
        speed = ds["section_speed_kmh"].values
        sec = ds["section"]
    else:
        speed = ds["speed_kmh"].values
        sec = ds["section"]
    classes = ds["motion_class"].values if "motion_class" in ds else None
    axes = [fig.add_subplot(grid[i // 2, i % 2]) for i in range(4)]
    for ax, (name, label, scale) in zip(axes, PANELS, strict=True):
        values = sec.sel(variable=name).values * scale
        if is_pass:
            ax.plot(speed, values, ".", ms=2.5, color="k", rasterized=True)
        else:
            _points_as_pixels(fig, ax, speed, values)
        if classes is not None:
            _shade(ax, speed, classes)
        ax.set_ylabel(label)
        ax.set_xlabel("speed [km/h]")
        ax.grid(alpha=0.25)
    if has_lle:
        ax = fig.add_subplot(grid[2, :])
        lle, unc = ds["lle"].values, ds["lle_uncertainty"].values
        ax.fill_between(speed, lle - unc, lle + unc, color="C0", alpha=0.3, lw=0,
                        label="uncertainty")  # fmt: skip
        ax.plot(speed, lle, color="C0", lw=1, label="largest Lyapunov exponent")
        ax.axhline(0, color="k", lw=0.8)
        if classes is not None:
            _shade(ax, speed, classes)
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("LLE [1/s]")
        ax.grid(alpha=0.25)
        present = sorted(set(merge_classes(classes)) if classes is not None else [])
        handles = [Patch(color=CLASS_COLORS.get(c, "#eee"), label=c) for c in present]
        ax.legend(handles=handles + ax.get_legend_handles_labels()[0], fontsize=8,
                  loc="upper left", ncol=4)  # fmt: skip
    head = title or "bifurcation diagram"
    if figure_label:
        head = f"{figure_label}: {head}"
    fig.suptitle(head)
    fig.tight_layout()
    return fig
