"""Periodic orbits of the half car at constant speed: batched shooting over speeds, and
continuation in speed or in any numeric parameter of the vehicle or the road.

The map is the stroboscopic map of the constant-speed kernel (same road table, same RK4
sub-steps), evaluated with its exact derivative by :func:`ridechaos.integrate._tangent.
orbit_kernel`. The section point is the state at ``t = k T`` with the front axle at a hump's
start, as in :func:`ridechaos.strobe_sweep`, so orbits and sections compare directly.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ridechaos.analysis._orbits import (
    Branch,
    Orbit,
    _continue,
    sorted_multipliers,
)
from ridechaos.analysis._switching import switch_with
from ridechaos.integrate import Numerics
from ridechaos.integrate._api import _pack_vehicles, configuration, threads_for
from ridechaos.integrate._tangent import orbit_kernel
from ridechaos.model import STATE_NAMES, Vehicle
from ridechaos.road import HumpField

EVENT_NAMES = ("lift_off_front", "lift_off_rear", "damper_switch_front", "damper_switch_rear",
               "stop_front", "stop_rear")

# parameters a branch can be continued in: name -> (object, field)
CONTINUATION_PARAMETERS = {
    "speed": ("speed", None),
    "hump-height": ("road", "h"), "hump-length": ("road", "S1"), "gap": ("road", "S2"),
    "ramp": ("road", "a"),
    **{name.replace("_", "-"): ("vehicle", name) for name in (
        "m_b", "J", "m_f", "m_r", "k_f1", "k_r1", "k_f2", "k_r2", "c_f1", "c_r1", "c_f2u",
        "c_f2d", "c_r2u", "c_r2d")},
}  # fmt: skip


class HalfCarMap:
    """The period-``n`` stroboscopic map of the half car on an endless hump field."""

    def __init__(self, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                 numerics: Numerics = Numerics(), n: int = 1, active=None,
                 split: bool = True):  # fmt: skip
        if road.n_humps is not None:
            raise ValueError("periodic orbits need an endless hump field (no --humps)")
        if not (isinstance(n, int | np.integer) and n >= 1):
            raise ValueError(f"n must be a whole number >= 1, got {n!r}")
        self.vehicle, self.road, self.numerics, self.n, self.active = (vehicle, road, numerics,
                                                                       int(n), active)  # fmt: skip
        # steps cut at the switching instants (the orbit's own map, RK4's order kept); False:
        # the map of the constant-speed kernel, step for step (what a simulation integrates)
        self.split = bool(split)
        self.last_saltations = None
        self.tab = road.strobe_table(numerics.steps_per_period, vehicle.wheelbase)
        # first period index from which both axles are on the (periodic) field
        self.n_base = int(max(0, -np.min(self.tab["foff"]), -np.min(self.tab["roff"])))

    def with_hump_height(self, h: float) -> HalfCarMap:
        """The same map for another hump height: the road table scales with ``h`` (its pieces
        and sub-steps do not move), so no table is rebuilt."""
        if self.road.h == 0:
            return HalfCarMap(self.vehicle, self.road.replace(h=h), self.numerics, self.n,
                              self.active, self.split)  # fmt: skip
        out = object.__new__(HalfCarMap)
        out.__dict__.update(self.__dict__)
        out.road = self.road.replace(h=h)
        f = h / self.road.h
        out.tab = {k: (v * f if k in ("zf", "sf", "zr", "sr") else v) for k, v in self.tab.items()}
        return out

    def _kernel_args(self, y, speeds, vehicles=None):
        """The orbit kernel's arguments (inputs, then the output arrays) for states ``y``."""
        y = np.array(np.atleast_2d(y), dtype=float, order="C")
        v = np.array(np.atleast_1d(speeds), dtype=float, order="C")
        m = v.size
        if vehicles is None and m == 1:
            if getattr(self, "_packed1", None) is None:
                self._packed1 = _pack_vehicles(self.vehicle, 1, self.active)
                self._packed1 = (np.ascontiguousarray(self._packed1[0].T), *self._packed1[1:])
            p, fast, act = self._packed1
        else:
            p, fast, act = _pack_vehicles(self.vehicle if vehicles is None else vehicles, m,
                                          self.active)  # fmt: skip
            p = np.ascontiguousarray(p.T)
        t = self.tab
        outs = (np.empty((m, 8)), np.empty((m, 8, 8)), np.empty(m),
                np.empty((m, len(EVENT_NAMES)), dtype=np.int64), np.empty(m, dtype=np.int64),
                np.empty(m, dtype=np.int8))  # fmt: skip
        return (y, v, p, fast, act, t["frac"], t["zf"], t["sf"], t["zr"], t["sr"], t["foff"],
                t["roff"], t["ds"], self.n_base, self.n, self.split, *outs)  # fmt: skip

    def compile(self) -> None:
        """Compile (or load from the cache) the orbit kernel for this map's argument types
        without running it: a caller can do it in a thread while another kernel runs."""
        import numba

        args = self._kernel_args(np.zeros(8), [1.0])
        orbit_kernel.compile(tuple(numba.typeof(a) for a in args))

    def evaluate_batch(self, y, speeds, vehicles=None):
        """``(P^n(y), M, int tr J, events, status)`` for states ``y`` (M, 8) at ``speeds``."""
        args = self._kernel_args(y, speeds, vehicles)
        with threads_for(args[1].size):  # waking the thread pool for one orbit costs 20x it
            orbit_kernel(*args)
        out_y, out_m, out_tr, out_ev, out_salt, status = args[-6:]
        self.last_saltations = out_salt
        return out_y, out_m, out_tr, out_ev, status

    def period(self, speed: float) -> float:
        return self.road.period / speed


def _newton_batch(hmap: HalfCarMap, y0, speeds, tol, max_iter):
    """Newton on every speed at once (the converged ones drop out of the batch)."""
    y = np.array(y0, dtype=float)
    v = np.asarray(speeds, dtype=float)
    m = v.size
    conv = np.zeros(m, dtype=bool)
    iters = np.zeros(m, dtype=np.int64)
    active = np.arange(m)
    for it in range(1, max_iter + 1):
        if active.size == 0:
            break
        py, mm, _, _, st = hmap.evaluate_batch(y[active], v[active])
        r = py - y[active]
        bad = (st != 0) | ~np.all(np.isfinite(r), axis=1)
        dy = np.zeros_like(r)
        good = ~bad
        if np.any(good):
            a = mm[good] - np.eye(8)[None]
            try:
                dy[good] = np.linalg.solve(a, -r[good][..., None])[..., 0]
            except np.linalg.LinAlgError:
                bad = np.ones_like(bad)
        y[active[good]] += dy[good]
        iters[active] = it
        scale = 1.0 + np.max(np.abs(y[active]), axis=1)
        done = good & (np.max(np.abs(dy), axis=1) < tol * scale)
        conv[active[done]] = True
        y[active[bad]] = np.nan
        active = active[~(done | bad)]
    return y, conv, iters


LIOUVILLE_TOL = 1e-8  # the Liouville residual an orbit's steps are refined to (split maps)
MAX_REFINED_STEPS = 4096  # steps per period the refinement stops at


def _solve(hmap, guess, v, tol, max_iter):
    """Newton at every speed, then the map, its derivative and the checks at the result."""
    y, conv, iters = _newton_batch(hmap, guess, v, tol, max_iter)
    safe = np.where(np.isfinite(y), y, 0.0)
    py, mm, tr, ev, st = hmap.evaluate_batch(safe, v)
    salt = hmap.last_saltations.copy()
    res = np.max(np.abs(py - safe), axis=1)
    conv &= (st == 0) & (res < 1e3 * tol * (1 + np.max(np.abs(safe), axis=1)))
    with np.errstate(divide="ignore", invalid="ignore"):
        liou = np.abs(np.log(np.abs(np.linalg.det(mm))) - tr)
    return {"y": y, "conv": conv, "iters": iters, "mm": mm, "ev": ev, "salt": salt, "res": res,
            "liou": liou}


def halfcar_orbits(speeds, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                   numerics: Numerics = Numerics(), n: int = 1, y0=None, tol: float = 1e-12,
                   max_iter: int = 25, active=None, split: bool = True,
                   liouville_tol: float | None = LIOUVILLE_TOL) -> xr.Dataset:  # fmt: skip
    """Period-``n`` orbits at constant ``speeds`` (m/s), all speeds in lockstep.

    The start of Newton at each speed is ``y0`` (default: a short run from rest, the section
    after ``min(transient, 10 s)``). A converged orbit with every ``|mu| < 1`` is certified
    ``stable``; Newton's residual, the iteration count and the Liouville residual
    ``|ln|det M| - int tr J dt|`` are kept as its evidence. With ``split`` (default) the steps
    are cut at the located switching instants (damper kinks, lift-offs, touchdowns, stops) and
    the tangent crosses a damped tyre's touchdown through its saltation matrix, so the
    multipliers keep RK4's 4th order; ``split=False`` gives the orbit of the constant-speed
    kernel's map (what a simulation from the orbit integrates).

    With ``split`` and ``liouville_tol`` (default 1e-8), an orbit whose Liouville residual is
    above it is solved again with twice the steps per period, from its point, until the
    residual is below it or the steps reach 4096: the residual is RK4's error in the map's
    volume contraction, largest at low speed where a period's steps are longest (2.1e-8 at
    30 km/h with 256 steps, 2e-9 with 512). ``steps_per_period`` says what each orbit used.
    ``liouville_tol=None``: every orbit at ``numerics.steps_per_period``.

    Returns an ``xarray.Dataset`` with ``point`` (speed, variable), ``multipliers_re`` and
    ``multipliers_im`` (speed, mu), ``max_modulus``, ``floquet_exponent`` (largest, 1/s),
    ``stable``, ``converged``, ``residual``, ``iterations``, ``liouville_residual``,
    ``steps_per_period``, ``events`` (speed, event) over the n periods and ``saltations``
    (touchdowns whose force jump the tangent crossed).
    """
    from ridechaos.integrate import strobe_sweep

    if liouville_tol is not None and not liouville_tol > 0:
        raise ValueError(f"liouville_tol must be > 0 or None, got {liouville_tol!r}")
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    hmap = HalfCarMap(vehicle, road, numerics, n, active, split)
    if y0 is None:
        warm = numerics.replace(transient=min(numerics.transient, 10.0), periods=1)
        guess = strobe_sweep(v, vehicle, road, warm, active=active)["section"].values[:, 0]
        guess = np.where(np.isfinite(guess), guess, 0.0)
    else:
        guess = np.broadcast_to(np.asarray(y0, dtype=float), (v.size, 8)).copy()
    r = _solve(hmap, guess, v, tol, max_iter)
    steps = np.full(v.size, int(numerics.steps_per_period), dtype=np.int64)
    if split and liouville_tol is not None:
        todo = r["conv"] & (r["liou"] > liouville_tol)
        s = int(numerics.steps_per_period)
        while np.any(todo) and 2 * s <= MAX_REFINED_STEPS:
            s *= 2
            idx = np.nonzero(todo)[0]
            fine = HalfCarMap(vehicle, road, numerics.replace(steps_per_period=s), n, active,
                              split)  # fmt: skip
            rf = _solve(fine, r["y"][idx], v[idx], tol, max_iter)
            ok = rf["conv"]
            for key, val in rf.items():
                if key == "iters":
                    r[key][idx[ok]] += val[ok]
                else:
                    r[key][idx[ok]] = val[ok]
            steps[idx[ok]] = s
            todo[:] = False
            todo[idx[ok]] = rf["liou"][ok] > liouville_tol
    y, conv, iters, mm, ev, salt, res, liou = (r[k] for k in ("y", "conv", "iters", "mm", "ev",
                                                             "salt", "res", "liou"))  # fmt: skip
    mus = np.array([sorted_multipliers(m) if np.all(np.isfinite(m)) else np.full(8, np.nan)
                    for m in mm])  # fmt: skip
    with np.errstate(divide="ignore", invalid="ignore"):
        maxmod = np.max(np.abs(mus), axis=1)
        period = road.period / v
        floquet = np.log(maxmod) / (n * period)
    point = np.where(conv[:, None], y, np.nan)
    cfg = configuration(vehicle, road, numerics, active, n=int(n), kind="periodic orbits")
    from ridechaos.units import ms_to_kmh

    return xr.Dataset(
        {
            "point": (("speed", "variable"), point, {"long_name": "section point of the orbit"}),
            "multipliers_re": (("speed", "mu"), mus.real),
            "multipliers_im": (("speed", "mu"), mus.imag),
            "max_modulus": ("speed", maxmod, {"long_name": "largest Floquet multiplier modulus"}),
            "floquet_exponent": ("speed", floquet, {"units": "1/s",
                                                    "long_name": "ln max|mu| / (n T)"}),
            "stable": ("speed", conv & (maxmod < 1.0)),
            "converged": ("speed", conv),
            "residual": ("speed", res, {"long_name": "max |P^n(y) - y| at the orbit"}),
            "iterations": ("speed", iters),
            "liouville_residual": ("speed", liou),
            "steps_per_period": ("speed", steps, {"long_name": "RK4 steps per period of the "
                                                               "orbit's map"}),
            "events": (("speed", "event"), ev),
            "saltations": ("speed", salt, {"long_name": "saltation matrices applied (touchdowns "
                                                        "with a force jump)"}),
        },
        coords={"speed": ("speed", v, {"units": "m/s"}),
                "speed_kmh": ("speed", ms_to_kmh(v), {"units": "km/h"}),
                "variable": list(STATE_NAMES), "mu": np.arange(8), "event": list(EVENT_NAMES)},
        attrs={"title": "ridechaos periodic orbits", "kind": "periodic orbits", "n": int(n),
               "configuration": json.dumps(cfg, sort_keys=True)},
    )  # fmt: skip


def halfcar_orbit(speed: float, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                  numerics: Numerics = Numerics(), n: int = 1, **kw) -> Orbit:  # fmt: skip
    """One orbit at ``speed`` (m/s), as an :class:`~ridechaos.analysis.Orbit` (plus events)."""
    ds = halfcar_orbits([speed], vehicle, road, numerics, n, **kw)
    mu = ds["multipliers_re"].values[0] + 1j * ds["multipliers_im"].values[0]
    orb = Orbit(point=ds["point"].values[0], multipliers=mu,
                converged=bool(ds["converged"].values[0]), residual=float(ds["residual"].values[0]),
                iterations=int(ds["iterations"].values[0]), period=road.period / speed, n=int(n),
                liouville_residual=float(ds["liouville_residual"].values[0]), parameter=speed)  # fmt: skip
    orb.events = {k: int(x) for k, x in zip(EVENT_NAMES, ds["events"].values[0], strict=True)}
    orb.saltations = int(ds["saltations"].values[0])
    orb.steps_per_period = int(ds["steps_per_period"].values[0])
    return orb


def _apply(parameter, value, vehicle, road):
    what, fld = CONTINUATION_PARAMETERS[parameter]
    if what == "road":
        return vehicle, road.replace(**{fld: value})
    return vehicle.replace(**{fld: value}), road


def _halfcar_evaluators(parameter, vehicle, road, numerics, speed, n):
    """``(evaluate, events_of)`` of the period-``n`` map as functions of ``(y, p)``, with ``p``
    the value of ``parameter`` (the other ones fixed). A value outside the parameter's domain
    (a negative hump height, say) gives NaN, so the continuation halves its step there."""
    base = HalfCarMap(vehicle, road, numerics, n)

    def hmap_for(value):
        if parameter == "speed":
            if not value > 0:
                raise ValueError("speed must be > 0")
            return base, value
        if parameter == "hump-height":
            if not value >= 0:
                raise ValueError("hump height must be >= 0")
            return base.with_hump_height(value), speed
        veh, rd = _apply(parameter, value, vehicle, road)
        return HalfCarMap(veh, rd, numerics, n), speed

    def evaluate(y, p):
        try:
            hm, v = hmap_for(p)
        except ValueError:
            return np.full(8, np.nan), np.full((8, 8), np.nan), np.nan
        py, mm, tr, _, st = hm.evaluate_batch(y[None], [v])
        if st[0] != 0:
            return np.full(8, np.nan), np.full((8, 8), np.nan), np.nan
        return py[0], mm[0], float(tr[0])

    def events_of(y, p):
        try:
            hm, v = hmap_for(p)
        except ValueError:
            return ()
        return tuple(int(e) for e in hm.evaluate_batch(y[None], [v])[3][0])

    return evaluate, events_of


def continue_halfcar(parameter: str, start: float, stop: float, vehicle: Vehicle = Vehicle(),
                     road: HumpField = HumpField(), numerics: Numerics = Numerics(),
                     speed: float | None = None, n: int = 1, y0=None, ds: float | None = None,
                     ds_max: float | None = None, tol: float = 1e-10,
                     max_points: int = 5000) -> Branch:  # fmt: skip
    """Continue the half car's period-``n`` orbit in ``parameter`` from ``start`` to ``stop``
    (SI units; ``speed`` in m/s; other parameters at the constant ``speed``), locating folds,
    period doublings, tori and grazings (a change of the events per period: a tyre starting or
    stopping to leave the road, a damper switching direction a different number of times)."""
    if parameter not in CONTINUATION_PARAMETERS:
        raise ValueError(f"parameter must be one of {', '.join(CONTINUATION_PARAMETERS)}, "
                         f"got {parameter!r}")  # fmt: skip
    if parameter != "speed" and not (speed is not None and speed > 0):
        raise ValueError("continuation in a vehicle or road parameter needs a speed > 0")
    evaluate, events_of = _halfcar_evaluators(parameter, vehicle, road, numerics, speed, n)
    if y0 is None:
        v0, veh0, rd0 = (start, vehicle, road) if parameter == "speed" else (
            speed, *_apply(parameter, start, vehicle, road))  # fmt: skip
        y0 = halfcar_orbits([v0], veh0, rd0, numerics, n, liouville_tol=None)["point"].values[0]
        if not np.all(np.isfinite(y0)):
            raise ValueError(f"no period-{n} orbit found at {parameter} = {start:g}")
    br = _continue(evaluate, np.asarray(y0, float), float(start), float(stop),
                   ds0=ds or 0.01, ds_max=ds_max or 0.1, tol=tol, max_iter=12,
                   max_points=max_points, events_of=events_of, name=parameter,
                   locate_tol=1e-9)  # fmt: skip
    return br


def switch_halfcar_branch(parameter: str, bifurcation: dict, stop: float,
                          vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                          numerics: Numerics = Numerics(), speed: float | None = None,
                          n: int = 1, ds: float = 0.01, ds_max: float = 0.05,
                          tol: float = 1e-10, max_points: int = 2000) -> Branch:  # fmt: skip
    """Switch at a period doubling of the half car's period-``n`` branch (a
    ``"period-doubling"`` entry of :func:`continue_halfcar` with the same arguments) onto the
    period-``2n`` branch, continued towards ``stop`` with detection and events as there."""
    if bifurcation.get("kind") != "period-doubling":
        raise ValueError(f"branch switching is for a period doubling, got {bifurcation.get('kind')!r}")
    if parameter != "speed" and not (speed is not None and speed > 0):
        raise ValueError("continuation in a vehicle or road parameter needs a speed > 0")
    p0 = float(bifurcation["parameter"])
    if not abs(stop - p0) > 0:
        raise ValueError("stop must differ from the period doubling's parameter")
    ev_n, _ = _halfcar_evaluators(parameter, vehicle, road, numerics, speed, n)
    ev_2n, events_2n = _halfcar_evaluators(parameter, vehicle, road, numerics, speed, 2 * n)
    return switch_with(ev_n, ev_2n, np.asarray(bifurcation["point"], dtype=float), p0,
                       float(stop), ds=ds, ds_max=ds_max, tol=tol, max_iter=12,
                       max_points=max_points, parameter=parameter, locate_tol=1e-9,
                       events_of=events_2n)  # fmt: skip


def stability_boundary(speeds, parameter: str, start: float, stop: float,
                       vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                       numerics: Numerics = Numerics(), n: int = 1,
                       progress=None) -> xr.Dataset:  # fmt: skip
    """Where the period-``n`` orbit first loses stability as ``parameter`` goes from ``start``
    to ``stop``, at each of ``speeds`` (m/s): one continuation per speed. Also where a tyre
    first leaves the road on the orbit (the first grazing).

    Returns ``loss_value`` and ``loss_kind`` (fold, period-doubling or torus; NaN / "" when the
    orbit stays stable), ``grazing_value`` (speed), and ``reached_end``.
    """
    if parameter == "speed":
        raise ValueError("a stability boundary over speed needs another parameter")
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    loss = np.full(v.size, np.nan)
    kind = np.full(v.size, "", dtype=object)
    graz = np.full(v.size, np.nan)
    reached = np.zeros(v.size, dtype=bool)
    for i, vi in enumerate(v):
        try:
            br = continue_halfcar(parameter, start, stop, vehicle, road, numerics, speed=vi, n=n)
        except ValueError:
            continue
        reached[i] = br.reached
        for b in br.bifurcations:
            if b["kind"] == "grazing" and np.isnan(graz[i]):
                graz[i] = b["parameter"]
            if b["kind"] != "grazing" and np.isnan(loss[i]):
                j = b["between_points"][0]
                if br.stable[j] and not br.stable[b["between_points"][1]]:
                    loss[i], kind[i] = b["parameter"], b["kind"]
        if progress:
            progress(i + 1, v.size)
    from ridechaos.units import ms_to_kmh

    return xr.Dataset(
        {"loss_value": ("boundary_speed", loss, {"long_name": f"{parameter} where the orbit "
                                                 "loses stability"}),
         "loss_kind": ("boundary_speed", kind.astype(str)),
         "grazing_value": ("boundary_speed", graz, {"long_name": f"{parameter} where a tyre "
                                                     "first leaves the road on the orbit"}),
         "reached_end": ("boundary_speed", reached)},
        coords={"boundary_speed": ("boundary_speed", v, {"units": "m/s"}),
                "boundary_speed_kmh": ("boundary_speed", ms_to_kmh(v), {"units": "km/h"})},
        attrs={"boundary_parameter": parameter, "n": int(n)},
    )  # fmt: skip


def continue_halfcar_bifurcation(bifurcation: dict, start: float, stop: float,
                                 parameter: str = "hump-height", vehicle: Vehicle = Vehicle(),
                                 road: HumpField = HumpField(), numerics: Numerics = Numerics(),
                                 n: int = 1, ds: float = 0.02, ds_max: float = 0.1,
                                 max_points: int = 400):  # fmt: skip
    """Follow a fold / period doubling / torus of the half car's period-``n`` orbit, located by
    :func:`continue_halfcar` in ``parameter`` (a road or vehicle parameter) at the speed
    ``start`` (m/s), in (``parameter``, speed) up to the speed ``stop``: the stability boundary
    as one curve, through any turn in speed (see :func:`ridechaos.analysis.continue_bifurcation`).
    Returns a :class:`BifurcationCurve` with ``p`` the parameter and ``q`` the speed (m/s)."""
    from ridechaos.analysis._curves import follow_bifurcation

    if parameter not in CONTINUATION_PARAMETERS or parameter == "speed":
        raise ValueError("parameter must be a road or vehicle parameter of "
                         f"{', '.join(k for k in CONTINUATION_PARAMETERS if k != 'speed')}")
    if not (start > 0 and stop > 0):
        raise ValueError("the speeds start and stop must be > 0 m/s")
    base = HalfCarMap(vehicle, road, numerics, n)

    def evaluate(y, p, v):
        if parameter == "hump-height":
            hm = base.with_hump_height(p)
        else:
            hm = HalfCarMap(*_apply(parameter, p, vehicle, road), numerics, n)
        py, mm, _, _, st = hm.evaluate_batch(y[None], [v])
        if st[0] != 0:
            return np.full(8, np.nan), np.full((8, 8), np.nan)
        return py[0], mm[0]

    p0 = float(bifurcation["parameter"])  # a hump height (m) against a speed (m/s): own scales
    return follow_bifurcation(evaluate, bifurcation, start=float(start), stop=float(stop),
                              names=(parameter, "speed"), ds=ds, ds_max=ds_max,
                              max_points=max_points, p_scale=abs(p0) or None)  # fmt: skip


def boundary_curves(boundary: xr.Dataset, start: float, stop: float, vehicle: Vehicle = Vehicle(),
                    road: HumpField = HumpField(), numerics: Numerics = Numerics(),
                    n: int = 1, max_points: int = 200) -> xr.Dataset:  # fmt: skip
    """The stability boundary of :func:`stability_boundary` traced as curves by two-parameter
    continuation (:func:`continue_halfcar_bifurcation`), through any turn in speed.

    A curve is seeded at each boundary point that no curve traced so far passes near (the
    bifurcation located there again, with its orbit) and followed both ways over the
    boundary's speed range. Returns ``curve_speed`` (m/s) and ``curve_value`` (curve,
    curve_point; NaN-padded) and ``curve_kind`` (curve).
    """
    parameter = boundary.attrs["boundary_parameter"]
    v = boundary["boundary_speed"].values
    kinds = boundary["loss_kind"].values
    v_lo, v_hi = float(v.min()), float(v.max())
    loss = boundary["loss_value"].values
    span_v, span_p = max(v_hi - v_lo, 1e-9), abs(stop - start)
    curves = []

    def covered(vi, pi):
        for _, cs, cp in curves:  # the distance to the curve's polyline, densified tenfold
            ok = np.isfinite(cs) & np.isfinite(cp)
            cs, cp = cs[ok], cp[ok]
            if cs.size < 2:
                continue
            t = np.linspace(0, cs.size - 1, 10 * cs.size)
            cs, cp = np.interp(t, np.arange(cs.size), cs), np.interp(t, np.arange(cp.size), cp)
            d2 = ((cs - vi) / span_v) ** 2 + ((cp - pi) / span_p) ** 2
            if np.any(d2[np.isfinite(d2)] < 0.03**2):
                return True
        return False

    for vi, k, li in zip(v, kinds, loss, strict=True):
        if k and np.isfinite(li) and not covered(vi, li):
            try:
                br = continue_halfcar(parameter, start, stop, vehicle, road, numerics, speed=vi,
                                      n=n)  # fmt: skip
            except ValueError:
                continue
            seed = min((b for b in br.bifurcations if b["kind"] == k),
                       key=lambda b: abs(b["parameter"] - li), default=None)
            if seed is not None:
                parts = []
                for end in (v_lo, v_hi):
                    if abs(end - vi) > 1e-12:
                        try:
                            parts.append(continue_halfcar_bifurcation(
                                seed, vi, end, parameter, vehicle, road, numerics, n,
                                max_points=max_points))  # fmt: skip
                        except ValueError:
                            pass
                if parts:
                    sp = np.concatenate([parts[0].q[::-1]] + [c.q[1:] for c in parts[1:]])
                    va = np.concatenate([parts[0].p[::-1]] + [c.p[1:] for c in parts[1:]])
                    inside = (va >= min(start, stop)) & (va <= max(start, stop))
                    curves.append((k, np.where(inside, sp, np.nan), np.where(inside, va, np.nan)))
    width = max((c[1].size for c in curves), default=0)
    sp = np.full((len(curves), width), np.nan)
    va = np.full((len(curves), width), np.nan)
    for i, (_, s, x) in enumerate(curves):
        sp[i, : s.size], va[i, : x.size] = s, x
    return xr.Dataset(
        {"curve_speed": (("curve", "curve_point"), sp, {"units": "m/s"}),
         "curve_value": (("curve", "curve_point"), va, {"long_name": f"{parameter} on the curve"}),
         "curve_kind": ("curve", np.array([c[0] for c in curves], dtype=object).astype(str))},
        attrs={"curve_parameter": parameter},
    )  # fmt: skip
