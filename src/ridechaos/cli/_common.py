"""Helpers shared by the commands: output folders, JSON, progress bars, region tables."""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ridechaos.io._files import atomic_path, write_text

if TYPE_CHECKING:  # annotations only: imported where used
    import numpy as np


class Progress:
    """A click progress bar on stderr driven by ``callback(n_done, n_total)``."""

    def __init__(self, label: str, total: int, enabled: bool = True):
        self.bar = click.progressbar(length=total, label=label, file=sys.stderr,
                                     show_pos=True, show_eta=True) if enabled else None  # fmt: skip
        self.done = 0
        if self.bar is not None:
            self.bar.__enter__()

    def __call__(self, n_done, n_total):
        if self.bar is not None:
            self.bar.update(n_done - self.done)
        self.done = n_done

    def close(self):
        if self.bar is not None:
            self.bar.__exit__(None, None, None)


def write_regions(rows: list[dict], folder: Path, stem: str = "regions") -> list[Path]:
    """The region table as CSV and JSON; returns the paths."""
    cols = ["transient_s", "class", "from_kmh", "to_kmh", "n_speeds", "boundary_kmh"]
    csv_path = folder / f"{stem}.csv"
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    json_path = write_text(folder / f"{stem}.json", json.dumps(rows, indent=1))
    return [csv_path, json_path]


# the most values a grid of the command line may hold (80 MB of float64): a finer grid is a
# typing slip, refused before it is allocated
MAX_GRID_POINTS = 10_000_000


def grid_count(lo: float, hi: float, step: float, hint: str = "--step",
               max_points: int = MAX_GRID_POINTS) -> int:  # fmt: skip
    """How many values ``lo, lo + step, ..., <= hi`` holds, counted without making them;
    ``click.BadParameter`` (on ``hint``) when that is more than ``max_points``."""
    count = math.floor((hi - lo) / step + 1e-9) + 1 if math.isfinite((hi - lo) / step) else math.inf
    if not count <= max_points:
        raise click.BadParameter(f"a step of {step:g} from {lo:g} to {hi:g} makes {float(count):.3g} "
                                 f"grid values; at most {max_points:,}: use a coarser step",
                                 param_hint=hint)  # fmt: skip
    return int(count)


def kmh_grid(lo: float, hi: float, step: float, numerics=None, hint: str = "--step") -> np.ndarray:
    """Speeds from ``lo`` to ``hi`` km/h every ``step`` (both ends included when on the grid).

    The grid is counted before it is made: more than ``MAX_GRID_POINTS`` speeds, or (with
    ``numerics``) more than a sweep's work bound allows even before the transients, are refused
    without allocating them.
    """
    import numpy as np

    for name, v in (("--from", lo), ("--to", hi), (hint, step)):
        if not (math.isfinite(v) and v > 0):
            raise click.BadParameter(f"must be a speed > 0 km/h, got {v}", param_hint=name)
    if hi < lo:
        raise click.BadParameter(f"--to ({hi}) must not be below --from ({lo})", param_hint="--to")
    if numerics is not None:
        from ridechaos.integrate._api import MAX_STEPS

        # every speed records numerics.periods periods: a lower bound of the sweep's work
        count = (hi - lo) / step + 1
        steps = count * numerics.periods * numerics.steps_per_period
        if not steps <= MAX_STEPS:
            raise click.BadParameter(
                f"{step:g} km/h from {lo:g} to {hi:g} makes {count:.3g} speeds: at least "
                f"{steps:.3g} RK4 steps ({numerics.periods} recorded periods x "
                f"{numerics.steps_per_period} steps each; the bound is {MAX_STEPS:.0e}); use a "
                "coarser step", param_hint=hint)  # fmt: skip
    n = grid_count(lo, hi, step, hint)
    # each grid value is the decimal number a person would write (30.01, not 30.010000000000002):
    # rounded to the decimals of --from and --step, so it round-trips through JSON and CSV
    decimals = max(_decimals(lo), _decimals(step))
    return np.round(lo + step * np.arange(n), decimals)


def exact_kmh(ds, speeds_kmh):
    """``ds`` with its ``speed_kmh`` coordinate set to the grid's own decimal values (the
    conversion m/s -> km/h would give 30.000000000000004 for 30)."""
    import numpy as np

    values = np.asarray(speeds_kmh, dtype=float)
    if ds.sizes["speed"] != values.size:
        return ds
    order = np.argsort(np.argsort(ds["speed"].values))  # sweeps up/down reorder the speeds
    grid = np.sort(values)[order]
    if not np.allclose(grid, ds["speed_kmh"].values, rtol=1e-12, atol=0):
        return ds
    return ds.assign_coords(speed_kmh=("speed", grid, ds["speed_kmh"].attrs))


def _decimals(x: float) -> int:
    """Decimal places of the shortest repr of ``x`` (at most 12)."""
    text = repr(float(x))
    if "e" in text:
        mant, exp = text.split("e")
        places = len(mant.split(".")[1]) if "." in mant else 0
        return min(12, max(0, places - int(exp)))
    return min(12, len(text.split(".")[1].rstrip("0"))) if "." in text else 0


def clean_json(obj):
    """``obj`` with NumPy scalars made plain and non-finite floats made ``None`` (strict JSON)."""
    import numpy as np

    if isinstance(obj, dict):
        return {k: clean_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean_json(v) for v in obj]
    if isinstance(obj, float | np.floating):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer | np.bool_):
        return obj.item()
    return obj
