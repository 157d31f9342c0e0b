"""Runs over a road with no period: one pass per speed, batched, with the time history.

A road profile has no excitation period, so there is no stroboscopic section: what applies is
the time history (and from it comfort and road holding, :mod:`ridechaos.comfort`). Each speed
drives from the road's start until its rear axle has left the last knot, then ``settle`` more
seconds. The step is the smaller of ``max_step`` and the time to cross one knot spacing, and
steps are split at every knot (the road is linear on every sub-step), so RK4 keeps its order.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ridechaos.integrate._api import (
    MAX_HISTORY_SAMPLES,
    MAX_SPEED,
    _attrs,
    _check_y0,
    _pack_vehicles,
    check_work,
    configuration,
    threads_for,
)
from ridechaos.integrate._numerics import Numerics, Status
from ridechaos.integrate._path import road_kernel
from ridechaos.model import STATE_NAMES, STATE_UNITS, ActiveForces, Vehicle
from ridechaos.model._equations import THETA_MAX, X_MAX
from ridechaos.road import HumpField, PeriodicRoad, RoadProfile
from ridechaos.units import ms_to_kmh


def road_extent(road) -> tuple[float, float, float]:
    """``(start, end, knot spacing)`` of a road in m; a hump field must have a number of humps."""
    if isinstance(road, RoadProfile):
        return road.start, road.end, road.spacing
    if isinstance(road, PeriodicRoad):
        if road.n_humps is None:
            raise ValueError("an endless periodic road has no end: give a number of humps, or "
                             "use the constant-speed sweep for its periodic motion")  # fmt: skip
        return road.start, road.n_humps * road.period, float(np.min(np.diff(road.s)))
    if isinstance(road, HumpField):
        if road.n_humps is None:
            raise ValueError("an endless hump field has no end: give a number of humps, or use "
                             "the constant-speed sweep for its periodic motion")  # fmt: skip
        return road.start, road.n_humps * road.period, road.period / 64
    raise TypeError(f"road must be a RoadProfile or a HumpField, got {type(road).__name__}")


def road_runs(road, speeds, vehicle: Vehicle = Vehicle(), active: ActiveForces | None = None,
              settle: float = 2.0, max_step: float = 1e-3, record_rate: float = 500.0,
              y0=None) -> xr.Dataset:  # fmt: skip
    """Constant-speed passes over ``road``, one per speed (m/s), with their time histories.

    Returns
    -------
    xarray.Dataset
        ``state`` (speed, sample, variable), ``time`` and ``position`` (speed, sample; NaN past
        a run's end), ``n_samples`` and ``status`` (speed); attributes with the configuration.
    """
    v = np.array(np.atleast_1d(np.asarray(speeds, dtype=float)), order="C", copy=True)
    if v.ndim != 1 or v.size == 0:
        raise ValueError("speeds must be a non-empty 1-D array")
    if not (np.all(np.isfinite(v)) and np.all(v > 0) and np.all(v <= MAX_SPEED)):
        raise ValueError(f"speeds must be > 0 and at most {MAX_SPEED:.1f} m/s (1000 km/h)")
    for name, x in (("settle", settle), ("max_step", max_step), ("record_rate", record_rate)):
        if not (math.isfinite(x) and x > 0 if name != "settle" else math.isfinite(x) and x >= 0):
            raise ValueError(f"{name} must be a finite number > 0, got {x!r}")
    start, end, spacing = road_extent(road)
    m = v.size
    p, fast, act = _pack_vehicles(vehicle, m, active)
    wheelbase = vehicle.wheelbase
    y = _check_y0(y0, m)
    t_end = (max(end - start, 0.0) + wheelbase) / v + settle
    dt_rec = 1.0 / record_rate
    rec_every = np.maximum(1, np.ceil(dt_rec / np.minimum(max_step, spacing / v) - 1e-9))
    rec_every = rec_every.astype(np.int64)
    dt = dt_rec / rec_every
    steps = float(np.sum(t_end / dt))
    check_work(steps, steps / 256, 256, f"this pass over the road at {m} speed(s)")
    n_rec = int(np.max(np.ceil(t_end / dt - 1e-9) // rec_every)) + 1
    if n_rec * m > MAX_HISTORY_SAMPLES:
        raise ValueError(f"these passes would keep {n_rec * m:.3g} samples (the bound is "
                         f"{MAX_HISTORY_SAMPLES:.0e}); lower --record-rate or use fewer speeds")
    ht = np.full((m, n_rec), np.nan)
    hs = np.full((m, n_rec), np.nan)
    hv = np.full((m, n_rec), np.nan)
    hy = np.full((m, n_rec, 8), np.nan)
    n_hist = np.zeros(m, dtype=np.int64)
    final = np.full((m, 8), np.nan)
    status = np.zeros(m, dtype=np.int8)
    tol = 1e-9 * spacing
    with threads_for(m):
        road_kernel(y, p, fast, act, road.pack(), wheelbase, float(start), v, t_end, dt, tol,
                    rec_every, ht, hs, hv, hy, n_hist, final, status)  # fmt: skip
    cfg = configuration(vehicle, road, Numerics(), active, settle=settle, max_step=max_step,
                        record_rate=record_rate)  # fmt: skip
    cfg.pop("numerics")
    attrs = _attrs(cfg, "passes over a road")
    attrs["road_name"] = getattr(road, "name", "hump field")
    return xr.Dataset(
        {
            "state": (("speed", "sample", "variable"), hy),
            "time": (("speed", "sample"), ht, {"units": "s"}),
            "position": (("speed", "sample"), hs, {"units": "m"}),
            "n_samples": ("speed", n_hist),
            "status": ("speed", status, {"flag_values": "0 ok, 1 diverged"}),
            "time_step": ("speed", dt, {"units": "s"}),
            "final_state": (("speed", "variable"), final),
        },
        coords={"speed": ("speed", v, {"units": "m/s"}),
                "speed_kmh": ("speed", ms_to_kmh(v), {"units": "km/h"}),
                "variable": list(STATE_NAMES), "unit": ("variable", list(STATE_UNITS))},
        attrs=attrs,
    )


def status_name(code: int) -> str:
    return Status(int(code)).name.lower()


def explain_divergence(t, y, vehicle=None) -> str:
    """Which quantity left the physical range, when, and by how much: read from the last
    recorded samples of a diverged run."""
    xm = X_MAX if vehicle is None else vehicle.x_max
    tm = THETA_MAX if vehicle is None else vehicle.theta_max
    names = (("body heave x_b", 0, xm, "m"), ("pitch theta", 2, tm, "rad"),
             ("front wheel x_f", 4, xm, "m"), ("rear wheel x_r", 6, xm, "m"))  # fmt: skip
    good = np.all(np.isfinite(y), axis=1)
    if not np.any(good):
        return "left the physical range at once"
    k = int(np.nonzero(good)[0][-1])
    worst = max(names, key=lambda n: abs(y[k, n[1]]) / n[2])
    label, i, lim, unit = worst
    return (f"{label} reached {y[k, i]:+.3g} {unit} at t = {t[k]:.3f} s, "
            f"{100 * abs(y[k, i]) / lim:.0f}% of its limit {lim:g} {unit}, just before the run "
            "left the physical range")  # fmt: skip
