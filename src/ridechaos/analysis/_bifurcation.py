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
from ridechaos.integrate import (
    Numerics,
    configuration,
    run_strobe,
    simulate_pass,
    strobe_dataset,
)
from ridechaos.integrate._api import check_sweep_work, run_strobe_windows
from ridechaos.model import Vehicle
from ridechaos.road import HumpField
from ridechaos.speed import PaperPass

if TYPE_CHECKING:
    import xarray as xr


def classify_arrays(speeds, log_stretch, section, status, vehicle: Vehicle, road: HumpField,
                    thresholds: Thresholds = Thresholds(), exponents=None) -> dict:  # fmt: skip
    """The evidence and the class of each speed from the arrays of a sweep run with
    ``lyapunov=True`` (``run_strobe``'s ``stretch``, ``section`` and ``status``): a dict of
    arrays ``lle``, ``lle_uncertainty``, ``section_drift``, ``period``, ``closed_curve_score``,
    ``motion_class``, ``reason`` (speed) and the ``lle_floor`` used.

    ``exponents``, optional: ``(lle, uncertainty)`` arrays over the speeds (1/s) that stand in
    for the estimate from ``log_stretch``, e.g. a longer record's (``extended_exponents``); the
    rules and thresholds are the same, only the exponent they read is the better one.
    """
    period_s = road.period / np.atleast_1d(np.asarray(speeds, dtype=float))
    if exponents is None:
        lle, se = lle_estimate(log_stretch, period_s)
    else:
        lle, se = (np.atleast_1d(np.asarray(x, dtype=float)) for x in exponents)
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
                 chunk: int = 512, progress=None, y0=None):
    """``run_strobe``'s arrays with exponents over speeds ``v`` (m/s, in sweep order): in chunks
    from rest (``independent``) or one speed at a time, each from the final state of the
    previous (``up`` / ``down``; the first from ``y0``, default rest)."""
    if mode == "independent":
        return _independent_arrays(v, vehicle, road, numerics, (numerics.transient,), chunk,
                                   progress)[0]  # fmt: skip
    start = None if y0 is None else np.asarray(y0, dtype=float)[None]
    return _sequential_arrays([v], vehicle, road, numerics, progress, start)[0]


def _sequential_arrays(chains, vehicle, road, numerics, progress=None, y0=None):
    """``sweep_arrays`` in sweep order for several chains of speeds (m/s, equal lengths) in
    lockstep: step ``i`` runs every chain's ``i``-th speed, each from its own chain's previous
    final state (the first from ``y0[c]``, default rest; a diverged one restarts from rest),
    in one kernel call (lanes of one block: the chains cost about one)."""
    k, n = len(chains), len(chains[0])
    y0 = np.zeros((k, 8)) if y0 is None else np.array(y0, dtype=float).reshape(k, 8)
    parts = []
    for i in range(n):
        vi = np.array([c[i] for c in chains])
        part = run_strobe(vi, vehicle, road, numerics, y0=y0, lyapunov=True)
        ok = np.all(np.isfinite(part[1]), axis=1)
        y0 = np.where(ok[:, None], part[1], 0.0)
        parts.append(part)
        if progress:
            progress(i + 1, n)
    return [tuple(np.concatenate([p[q][c : c + 1] for p in parts]) for q in range(5))
            for c in range(k)]  # fmt: skip


def _independent_arrays(v, vehicle, road, numerics, transients, chunk, progress):
    """One tuple of ``run_strobe`` arrays per transient, every speed from rest, in chunks (all
    transients recorded in one run per chunk)."""
    check_sweep_work(v, road, numerics.replace(transient=max(transients)), True,
                     f"this sweep of {v.size} speed(s)")  # fmt: skip
    parts = []
    for i in range(0, v.size, chunk):
        parts.append(run_strobe_windows(v[i : i + chunk], vehicle, road, numerics, transients,
                                        lyapunov=True))  # fmt: skip
        if progress:
            progress(min(i + chunk, v.size), v.size)
    return [tuple(np.concatenate([p[w][k] for p in parts]) for k in range(5))
            for w in range(len(transients))]  # fmt: skip


def _sweep_dataset(v, out, vehicle, road, numerics, mode, thresholds):
    ds = strobe_dataset(v, out, vehicle, road, numerics, lyapunov=True)
    ds.attrs["sweep_mode"] = mode
    cfg = configuration(vehicle, road, numerics, None, lyapunov=True, sweep_mode=mode)
    ds.attrs["configuration"] = json.dumps(cfg, sort_keys=True)
    return classify_sweep(ds, vehicle, road, thresholds)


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
    return _sweep_dataset(v, out, vehicle, road, numerics, mode, thresholds)


def sequential_sweeps(speeds, modes, vehicle: Vehicle = Vehicle(),
                      road: HumpField = HumpField(), numerics: Numerics = Numerics(),
                      thresholds: Thresholds = Thresholds(), progress=None) -> list:  # fmt: skip
    """``constant_sweep(speeds, ..., mode=m)`` for each sequential mode ``m`` (``up``,
    ``down``), the chains run in lockstep (one kernel call per step for all of them): one
    dataset per mode, each the same as its own sweep, for about the time of one."""
    v = np.sort(np.atleast_1d(np.asarray(speeds, dtype=float)))
    for m in modes:
        if m not in ("up", "down"):
            raise ValueError(f"mode must be up or down, got {m!r}")
    chains = [v if m == "up" else v[::-1] for m in modes]
    outs = _sequential_arrays(chains, vehicle, road, numerics, progress)
    return [_sweep_dataset(c, out, vehicle, road, numerics, m, thresholds)
            for c, out, m in zip(chains, outs, modes, strict=True)]  # fmt: skip


def constant_sweeps(speeds, transients, vehicle: Vehicle = Vehicle(),
                    road: HumpField = HumpField(), numerics: Numerics = Numerics(),
                    thresholds: Thresholds = Thresholds(), chunk: int = 512,
                    progress=None) -> list:  # fmt: skip
    """Independent sweeps (every speed from rest) for several transients (s) in one run.

    Returns one dataset per transient, each the same as ``constant_sweep(speeds, vehicle,
    road, numerics.replace(transient=t))`` (the trajectory from rest and its tangent are the
    same up to the shorter transient's record, so one run to the end of the longest records
    them all): the work of the longest sweep alone.
    """
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    ts = [float(t) for t in transients]
    outs = _independent_arrays(v, vehicle, road, numerics, ts, chunk, progress)
    return [_sweep_dataset(v, out, vehicle, road, numerics.replace(transient=t), "independent",
                           thresholds) for t, out in zip(ts, outs, strict=True)]  # fmt: skip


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


def quasi_static_sweep(speeds, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                       numerics: Numerics = Numerics(), mode: str = "up",
                       thresholds: Thresholds = Thresholds(), progress=None) -> xr.Dataset:
    """The quasi-static reading of a slow pass from the continued period-1 orbit.

    The speeds are sorted in the pass's direction (``up`` / ``down``) and the period-1 orbit is
    followed along them by Newton, each speed started from the previous speed's orbit (the
    first from a short run from rest). While the followed orbit is certified stable (converged
    Newton, every ``|mu| < 1``), a slow pass rides on it: each such speed is then simulated from
    the orbit's point (no transient, ``numerics.periods`` periods with exponents) and
    classified like any sweep, all speeds at once. From the first speed where the followed
    orbit is not certified on, the reading falls back to the sequential sweep of
    :func:`constant_sweep` (each speed from the previous speed's final state, with the full
    transient), since a slow pass leaves an orbit that lost stability.

    Returns the dataset of :func:`constant_sweep` with ``orbit_max_modulus`` and
    ``from_orbit`` (speed) added and attribute ``reading = "continuation"``.
    """
    from ridechaos.analysis._halfcar_orbits import HalfCarMap, _newton_batch, halfcar_orbits

    if mode not in ("up", "down"):
        raise ValueError(f"mode must be up or down, got {mode!r}")
    v = np.sort(np.atleast_1d(np.asarray(speeds, dtype=float)))
    if mode == "down":
        v = v[::-1]
    maxmod = np.full(v.size, np.nan)
    points = np.full((v.size, 8), np.nan)
    n_ok = 0
    if road.n_humps is None:  # orbits live on endless fields only
        # the sweep kernel's own map (steps not cut at switches), so the orbit is exactly
        # what the simulation that follows integrates
        hmap = HalfCarMap(vehicle, road, numerics, split=False)
        first = halfcar_orbits(v[:1], vehicle, road, numerics)  # from a short run from rest
        guess = first["point"].values[0]
        for i in range(v.size):
            if not np.all(np.isfinite(guess)):
                break
            y, conv, _ = _newton_batch(hmap, guess[None], v[i : i + 1], 1e-12, 25)
            if not conv[0]:
                break
            _, mm, _, _, st = hmap.evaluate_batch(y, v[i : i + 1])
            maxmod[i] = float(np.max(np.abs(np.linalg.eigvals(mm[0])))) if st[0] == 0 else np.nan
            if not maxmod[i] < 1.0:
                break
            points[i] = guess = y[0]
            n_ok = i + 1
            if progress:
                progress(i + 1, 2 * v.size)
    parts = []
    if n_ok:
        # the orbit is a point of the periodic regime, where both axles are on the humps: start
        # there (the front axle n_base periods into the field) and keep one period of transient,
        # so the first sample's exponent has a period behind it
        shifted = road.replace(start=road.start + HalfCarMap(vehicle, road, numerics).n_base
                               * road.period)  # fmt: skip
        one_period = numerics.replace(transient=road.period / float(np.max(v[:n_ok])))
        parts.append(run_strobe(v[:n_ok], vehicle, shifted, one_period, y0=points[:n_ok],
                                lyapunov=True))  # fmt: skip
    if n_ok < v.size:  # sequential from where the orbit was left (or from rest)
        y0 = parts[0][1][-1] if n_ok else None
        if y0 is not None and not np.all(np.isfinite(y0)):
            y0 = None
        parts.append(sweep_arrays(v[n_ok:], vehicle, road, numerics, mode, y0=y0))
    out = tuple(np.concatenate([p[k] for p in parts]) for k in range(5))
    if progress:
        progress(2 * v.size, 2 * v.size)
    ds = strobe_dataset(v, out, vehicle, road, numerics, lyapunov=True)
    ds.attrs["sweep_mode"] = mode
    ds.attrs["reading"] = "continuation"
    cfg = configuration(vehicle, road, numerics, None, lyapunov=True, sweep_mode=mode,
                        reading="continuation")  # fmt: skip
    ds.attrs["configuration"] = json.dumps(cfg, sort_keys=True)
    ds = classify_sweep(ds, vehicle, road, thresholds)
    ds["orbit_max_modulus"] = ("speed", maxmod, {
        "long_name": "largest multiplier modulus of the followed orbit (NaN past its end)"})
    ds["from_orbit"] = ("speed", np.arange(v.size) < n_ok, {
        "long_name": "simulated from the continued orbit (else sequentially, full transient)"})
    return ds
