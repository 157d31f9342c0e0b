"""Bifurcation sweeps of the half car: sections, exponents and classes against speed."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np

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
from ridechaos.integrate import Numerics, configuration, run_strobe, simulate_pass, strobe_dataset
from ridechaos.model import Vehicle
from ridechaos.road import HumpField
from ridechaos.speed import PaperPass

if TYPE_CHECKING:
    import xarray as xr


def classify_arrays(speeds, log_stretch, section, status, vehicle: Vehicle, road: HumpField,
                    thresholds: Thresholds = Thresholds()) -> dict:  # fmt: skip
    """The evidence and the class of each speed from the arrays of a sweep run with
    ``lyapunov=True`` (``run_strobe``'s ``stretch``, ``section`` and ``status``): a dict of
    arrays ``lle``, ``lle_uncertainty``, ``section_drift``, ``period``, ``closed_curve_score``,
    ``motion_class``, ``reason`` (speed) and the ``lle_floor`` used."""
    period_s = road.period / np.atleast_1d(np.asarray(speeds, dtype=float))
    lle, se = lle_estimate(log_stretch, period_s)
    scaled = scaled_displacements(section, section_scales(road.h, vehicle.wheelbase))
    drift = section_drift(scaled)
    floor = thresholds.lle_floor if thresholds.lle_floor is not None else default_floor(vehicle)
    n = scaled.shape[0]
    per = np.zeros(n, dtype=np.int64)
    score = np.full(n, np.nan)
    classes, reasons = [], []
    for i in range(n):
        ok = int(status[i]) == 0
        if ok:
            per[i] = return_period(scaled[i], thresholds.tol, thresholds.n_max)
            closed, score[i] = (False, np.nan) if per[i] else closed_curve(
                scaled[i], thresholds.roughness, thresholds.max_gap)  # fmt: skip
        else:
            closed = False
        c, r = classify_one(int(status[i]), lle[i], se[i], drift[i], per[i], closed, floor,
                            thresholds)  # fmt: skip
        classes.append(c)
        reasons.append(r)
    return {"lle": lle, "lle_uncertainty": se, "section_drift": drift, "period": per,
            "closed_curve_score": score,
            "motion_class": np.array(classes, dtype=object).astype(str),
            "reason": np.array(reasons, dtype=object).astype(str), "lle_floor": floor}


def thresholds_json(thresholds: Thresholds, floor: float) -> str:
    return json.dumps({**thresholds.to_dict(), "lle_floor_used": floor})


def classify_sweep(ds: xr.Dataset, vehicle: Vehicle, road: HumpField,
                   thresholds: Thresholds = Thresholds()) -> xr.Dataset:  # fmt: skip
    """Add the evidence and the class of each speed to a sweep made with ``lyapunov=True``.

    Adds ``lle`` and ``lle_uncertainty`` (1/s), ``section_drift``, ``period`` (0: none),
    ``closed_curve_score``, ``motion_class`` and ``reason`` (speed); attribute ``thresholds``.
    """
    if "log_stretch" not in ds:
        raise ValueError("classification needs a sweep run with lyapunov=True")
    c = classify_arrays(ds["speed"].values, ds["log_stretch"].values, ds["section"].values,
                        ds["status"].values, vehicle, road, thresholds)  # fmt: skip
    out = ds.copy()
    out["lle"] = ("speed", c["lle"], {"units": "1/s", "long_name": "largest Lyapunov exponent"})
    out["lle_uncertainty"] = ("speed", c["lle_uncertainty"], {
        "units": "1/s", "long_name": "movement of the running LLE over the last half"})  # fmt: skip
    out["section_drift"] = ("speed", c["section_drift"], {"units": "hump heights"})
    out["period"] = ("speed", c["period"], {"long_name": "return period of the section (0: none)"})
    out["closed_curve_score"] = ("speed", c["closed_curve_score"])
    out["motion_class"] = ("speed", c["motion_class"])
    out["reason"] = ("speed", c["reason"])
    out.attrs["thresholds"] = thresholds_json(thresholds, c["lle_floor"])
    return out


def sweep_arrays(v, vehicle: Vehicle, road: HumpField, numerics: Numerics, mode: str,
                 chunk: int = 512, progress=None):
    """``run_strobe``'s arrays with exponents over speeds ``v`` (m/s, in sweep order): in chunks
    from rest (``independent``) or one speed at a time, each from the final state of the
    previous (``up`` / ``down``)."""
    parts = []
    if mode == "independent":
        for i in range(0, v.size, chunk):
            parts.append(run_strobe(v[i : i + chunk], vehicle, road, numerics, lyapunov=True))
            if progress:
                progress(min(i + chunk, v.size), v.size)
    else:
        y0 = np.zeros(8)
        for i, vi in enumerate(v):
            part = run_strobe([vi], vehicle, road, numerics, y0=y0, lyapunov=True)
            final = part[1][0]
            y0 = final if np.all(np.isfinite(final)) else np.zeros(8)
            parts.append(part)
            if progress:
                progress(i + 1, v.size)
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(5))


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
    out = sweep_arrays(v, vehicle, road, numerics, mode, chunk, progress)
    ds = strobe_dataset(v, out, vehicle, road, numerics, lyapunov=True)
    ds.attrs["sweep_mode"] = mode
    cfg = configuration(vehicle, road, numerics, None, lyapunov=True, sweep_mode=mode)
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
