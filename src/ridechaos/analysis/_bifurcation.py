"""Bifurcation sweeps of the half car: sections, exponents and classes against speed."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ridechaos.analysis._classify import (
    Thresholds,
    classify_one,
    closed_curve,
    default_floor,
    lle_estimate,
    return_period,
    scaled_displacements,
    section_drift,
    section_scales,
)
from ridechaos.analysis._names import MODES  # noqa: F401  (re-exported)
from ridechaos.integrate import Numerics, simulate_pass, strobe_sweep
from ridechaos.model import Vehicle
from ridechaos.road import HumpField
from ridechaos.speed import PaperPass


def classify_sweep(ds: xr.Dataset, vehicle: Vehicle, road: HumpField,
                   thresholds: Thresholds = Thresholds()) -> xr.Dataset:  # fmt: skip
    """Add the evidence and the class of each speed to a sweep made with ``lyapunov=True``.

    Adds ``lle`` and ``lle_uncertainty`` (1/s), ``section_drift``, ``period`` (0: none),
    ``closed_curve_score``, ``motion_class`` and ``reason`` (speed); attribute ``thresholds``.
    """
    if "log_stretch" not in ds:
        raise ValueError("classification needs a sweep run with lyapunov=True")
    period_s = road.period / ds["speed"].values
    lle, se = lle_estimate(ds["log_stretch"].values, period_s)
    scaled = scaled_displacements(ds["section"].values, section_scales(road.h, vehicle.wheelbase))
    drift = section_drift(scaled)
    floor = thresholds.lle_floor if thresholds.lle_floor is not None else default_floor(vehicle)
    n = scaled.shape[0]
    per = np.zeros(n, dtype=np.int64)
    score = np.full(n, np.nan)
    classes, reasons = [], []
    for i in range(n):
        ok = int(ds["status"].values[i]) == 0
        if ok:
            per[i] = return_period(scaled[i], thresholds.tol, thresholds.n_max)
            closed, score[i] = (False, np.nan) if per[i] else closed_curve(
                scaled[i], thresholds.roughness, thresholds.max_gap)  # fmt: skip
        else:
            closed = False
        c, r = classify_one(int(ds["status"].values[i]), lle[i], se[i], drift[i], per[i],
                            closed, floor, thresholds)  # fmt: skip
        classes.append(c)
        reasons.append(r)
    out = ds.copy()
    out["lle"] = ("speed", lle, {"units": "1/s", "long_name": "largest Lyapunov exponent"})
    out["lle_uncertainty"] = ("speed", se, {
        "units": "1/s", "long_name": "movement of the running LLE over the last half"})  # fmt: skip
    out["section_drift"] = ("speed", drift, {"units": "hump heights"})
    out["period"] = ("speed", per, {"long_name": "return period of the section (0: none)"})
    out["closed_curve_score"] = ("speed", score)
    out["motion_class"] = ("speed", np.array(classes, dtype=object).astype(str))
    out["reason"] = ("speed", np.array(reasons, dtype=object).astype(str))
    out.attrs["thresholds"] = json.dumps({**thresholds.to_dict(), "lle_floor_used": floor})
    return out


def constant_sweep(speeds, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                   numerics: Numerics = Numerics(), mode: str = "independent",
                   thresholds: Thresholds = Thresholds(), chunk: int = 512,
                   progress=None) -> xr.Dataset:  # fmt: skip
    """A classified constant-speed bifurcation sweep over ``speeds`` (m/s, in sweep order).

    Parameters
    ----------
    mode : {"independent", "up", "down"}
        ``independent``: every speed from rest, batched over the cores. ``up`` / ``down``:
        quasi-static continuation; speeds are sorted ascending / descending and each starts
        from the final state of the previous one (sequential, one trajectory at a time).
    progress : callable ``progress(n_done, n_total)``, optional
        Called as the sweep advances (the CLI draws its bar with it).
    """
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    if mode not in ("independent", "up", "down"):
        raise ValueError(f"mode must be independent, up or down, got {mode!r}")
    if mode != "independent":
        v = np.sort(v) if mode == "up" else np.sort(v)[::-1]
    parts = []
    if mode == "independent":
        for i in range(0, v.size, chunk):
            parts.append(strobe_sweep(v[i : i + chunk], vehicle, road, numerics, lyapunov=True))
            if progress:
                progress(min(i + chunk, v.size), v.size)
    else:
        y0 = np.zeros(8)
        for i, vi in enumerate(v):
            part = strobe_sweep([vi], vehicle, road, numerics, y0=y0, lyapunov=True)
            final = part["final_state"].values[0]
            y0 = final if np.all(np.isfinite(final)) else np.zeros(8)
            parts.append(part)
            if progress:
                progress(i + 1, v.size)
    ds = parts[0]
    if len(parts) > 1:
        ds = xr.concat(parts, dim="speed", data_vars="all", coords="different",
                       compat="equals", join="outer", combine_attrs="override")  # fmt: skip
    ds.attrs["sweep_mode"] = mode
    cfg = json.loads(ds.attrs["configuration"])
    cfg["sweep_mode"] = mode
    ds.attrs["configuration"] = json.dumps(cfg, sort_keys=True)
    return classify_sweep(ds, vehicle, road, thresholds)


def pass_sweep(direction: str, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
               numerics: Numerics = Numerics(), k: float = 1.0, lead_in: float = 0.0,
               v_from_kmh=None, v_to_kmh=None) -> xr.Dataset:  # fmt: skip
    """The paper's variable-speed bifurcation diagram: one pass, the section at each hump start
    against the speed at that instant. No class per speed: a pass never settles on an attractor
    (use ``constant_sweep(mode="up"/"down")`` for the quasi-static reading)."""
    prof = PaperPass(direction=direction, k=k, lead_in=lead_in, v_from_kmh=v_from_kmh,
                     v_to_kmh=v_to_kmh)  # fmt: skip
    ds = simulate_pass(prof, vehicle, road, numerics)
    ds.attrs["sweep_mode"] = direction
    return ds
