"""What the crossing speeds are written as: ``bumps.csv`` and a figure."""

from __future__ import annotations

import csv
from pathlib import Path

BUMP_COLUMNS = ("id", "shape", "height_m", "length_m", "speed_limit_kmh", "speed_kmh",
                "binding", "binding_value", "binding_limit", "autoware_kmh", "apollo_kmh",
                "peak_body_acceleration_g", "mtvv_seat", "vdv_seat", "min_load_ratio_front",
                "min_load_ratio_rear", "travel_share_front", "travel_share_rear")  # fmt: skip


def bump_rows(results) -> list[dict]:
    """One flat row per bump of :func:`crossing_speeds`'s results (the columns of bumps.csv)."""
    rows = []
    for r in results:
        fig = r["figures"] or {}
        b = r["binding"] or {}
        row = {k: r.get(k) for k in ("id", "shape", "height_m", "length_m", "speed_limit_kmh",
                                     "speed_kmh", "autoware_kmh", "apollo_kmh")}  # fmt: skip
        row.update(binding=b.get("name"), binding_value=b.get("value"),
                   binding_limit=b.get("limit"))
        for k in BUMP_COLUMNS[11:]:
            row[k] = fig.get(k)
        rows.append(row)
    return rows


def write_bumps_csv(path, results) -> Path:
    """Write ``bumps.csv``: one row per bump, :data:`BUMP_COLUMNS` (empty where none)."""
    from ridechaos.io._files import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(BUMP_COLUMNS))
        w.writeheader()
        for row in bump_rows(results):
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    return path


def plot_crossing_speeds(results, autoware=None, title: str | None = None):
    """Crossing speed against bump height, one line per bump length and shape, with
    Autoware's line and Apollo's constant beside it; returns the matplotlib figure."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    from ridechaos.av._apollo import apollo_speed
    from ridechaos.av._autoware import AutowareParams, autoware_speed

    aw = AutowareParams() if autoware is None else autoware
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    groups = {}
    for r in results:  # lengths measured on a map carry its geometry's rounding: to 0.1 m
        groups.setdefault((r["shape"], round(r["length_m"], 1)), []).append(r)
    for (shape, length), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["height_m"])
        h = np.array([1e3 * r["height_m"] for r in rs])
        v = np.array([np.nan if r["speed_kmh"] is None else r["speed_kmh"] for r in rs])
        ax.plot(h, v, "o-", ms=3.5, label=f"{shape}, {length:g} m")
        none = [1e3 * r["height_m"] for r in rs if r["speed_kmh"] is None]
        if none:  # no admissible speed: marked on the axis
            ax.plot(none, [0.0] * len(none), "x", ms=7, color=ax.lines[-1].get_color(),
                    clip_on=False)  # fmt: skip
    if any(r["speed_kmh"] is None for r in results):
        ax.plot([], [], "x", color="0.3", label="no admissible speed")
    hs = [r["height_m"] for r in results] or [0.05]
    hh = np.linspace(0.0, max(0.32, 1.05 * max(hs)), 200)
    ax.plot(1e3 * hh, autoware_speed(hh, aw), "k--", lw=1.5, label="Autoware (height only)")
    ax.axhline(apollo_speed(), color="0.4", ls=":", lw=1.5, label="Apollo (10 mph, every bump)")
    ax.set_xlabel("bump height [mm]")
    ax.set_ylabel("crossing speed [km/h]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    if title:
        ax.set_title(title, fontsize=10)
    return fig
