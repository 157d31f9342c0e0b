"""The speed profile an autonomous vehicle should drive over a road.

Formulation (``docs/planning.md``). Along the road the planner chooses the speeds ``v_k`` at the
boundaries of stretches ``Delta s`` long; between two boundaries the acceleration is constant.
It minimises

    J = w_t T + D,    D = integral of a_w(t)^2 dt  (m^2/s^3)

(travel time ``T`` weighted by ``w_t``, and the frequency-weighted (ISO 2631-1 Wk) seat
acceleration's energy), subject to ``v <= v_limit``, ``|a_x| <= a_max``, and on every stretch:
peak vertical body acceleration below a limit, tyre load never below a fraction of its static
value, no bump-stop contact.

Solver: the batched nonlinear kernel drives the whole road at every speed of the grid; each
stretch's cost and admissibility at each speed come from those passes (the samples while the
front axle is on the stretch, plus the wheelbase's lag for the rear). Dynamic programming over
(stretch boundary, speed) finds the optimum on that grid, exactly. The grid profile is then
smoothed to the jerk limit (a centred moving average of the speed over ``2 a_max / j_max``
seconds, which bounds the jerk by construction and never raises the speed above its window's
maximum), and one continuous simulation of the whole smoothed pass (variable speed, the real
kernel) gives the reported figures and checks every constraint at every RK4 step. The grid plan
is then refined on the real pass (``_refine.py``: a jerk-limited family with six numbers per hump
zone, Nelder-Mead on ``J``); the refined profile is kept when it holds every constraint and
lowers ``J``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ridechaos.model import Vehicle
from ridechaos.units import kmh_to_ms, ms_to_kmh


@dataclass(frozen=True)
class PlanLimits:
    """What a plan must respect. Speeds in km/h, the rest SI."""

    v_max_kmh: float = 50.0
    v_min_kmh: float = 5.0
    a_max: float = 2.0
    jerk_max: float = 2.5
    peak_accel_g: float = 0.5
    min_load_ratio: float = 0.0
    allow_stops: bool = False

    def __post_init__(self):
        for name in ("v_max_kmh", "v_min_kmh", "a_max", "jerk_max", "peak_accel_g"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if self.v_min_kmh >= self.v_max_kmh:
            raise ValueError(f"v_min_kmh ({self.v_min_kmh:g}) must be below v_max_kmh "
                             f"({self.v_max_kmh:g})")  # fmt: skip
        if not (math.isfinite(self.min_load_ratio) and 0 <= self.min_load_ratio < 1):
            raise ValueError(f"min_load_ratio must be in [0, 1), got {self.min_load_ratio!r}")


@dataclass(frozen=True)
class PlanGrid:
    """The grid the optimum is found on: stretch length (m), speed step (km/h), the weighted
    acceleration's sample rate (Hz)."""

    ds: float = 2.5
    dv_kmh: float = 1.25
    record_rate: float = 200.0

    def __post_init__(self):
        for name in ("ds", "dv_kmh", "record_rate"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")


class NoAdmissiblePlan(ValueError):
    """No speed profile on the grid satisfies the limits."""


def stretch_table(road, vehicle: Vehicle, limits: PlanLimits, grid: PlanGrid):
    """Cost and admissibility of every stretch at every grid speed, from batched constant-speed
    passes: ``(s_edges, speeds_ms, energy[k, i], admissible[k, i], why[k, i])``."""
    from ridechaos.comfort._iso2631 import weighted_signal
    from ridechaos.comfort._road import pass_signals
    from ridechaos.integrate._roads import road_runs

    n_v = int(math.floor((limits.v_max_kmh - limits.v_min_kmh) / grid.dv_kmh + 1e-9)) + 1
    kmh = limits.v_min_kmh + grid.dv_kmh * np.arange(n_v)
    if kmh[-1] < limits.v_max_kmh - 1e-9:
        kmh = np.append(kmh, limits.v_max_kmh)
    v = kmh_to_ms(kmh)
    s0, s1 = road.start, road.end + vehicle.wheelbase
    n_k = max(1, int(math.ceil((s1 - s0) / grid.ds - 1e-9)))
    edges = s0 + grid.ds * np.arange(n_k + 1)
    ds = road_runs(road, v, vehicle, settle=0.0, record_rate=grid.record_rate)
    energy = np.zeros((n_k, v.size))
    peak = np.zeros((n_k, v.size))
    low = np.full((n_k, v.size), np.inf)
    stop = np.zeros((n_k, v.size), dtype=bool)
    ok_run = ds["status"].values == 0
    fs = grid.record_rate
    for i in range(v.size):
        n = int(ds["n_samples"].values[i])
        y = ds["state"].values[i, :n]
        s = ds["position"].values[i, :n]
        if not ok_run[i]:
            continue
        sig = pass_signals(y, s, v[i], vehicle, road)
        aw = weighted_signal(sig["a_seat"], fs, "Wk", pad=True)
        ratio = np.min(sig["ratio"], axis=1)
        on_stop = np.any(sig["on_stop"], axis=1)
        k = np.clip(np.searchsorted(edges, s, side="right") - 1, 0, n_k - 1)
        energy[:, i] = np.bincount(k, aw * aw / fs, minlength=n_k)
        np.maximum.at(peak[:, i], k, np.abs(sig["a_body"]) / vehicle.g)
        np.minimum.at(low[:, i], k, ratio)
        np.logical_or.at(stop[:, i], k, on_stop)
    # the body rings on after a hump: a stretch's verdict holds for the stretch before it too
    # (the speed there is what carries the car onto the hump)
    bad_peak = peak > limits.peak_accel_g
    bad_load = low <= limits.min_load_ratio
    bad_stop = stop & (not limits.allow_stops)
    bad = bad_peak | bad_load | bad_stop | ~ok_run[None, :]
    why = np.where(~ok_run[None, :], "diverged", np.where(bad_stop, "stop contact", np.where(
        bad_load, "tyre load", np.where(bad_peak, "peak acceleration", ""))))  # fmt: skip
    return edges, v, energy, ~bad, why


def dp_plan(edges, v, energy, admissible, time_weight: float, a_max: float, v_limit,
            v_start=None):  # fmt: skip
    """The optimal boundary speeds on the grid: ``(speed index per boundary, cost, time)``.

    ``v_limit[k]`` (m/s) bounds the speed on stretch ``k``; ``v_start`` (m/s) fixes the first
    boundary's speed to the nearest grid speed (default: free)."""
    n_k, n_v = energy.shape
    ds = np.diff(edges)
    inf = np.inf
    cost = np.full(n_v, inf)
    if v_start is None:
        cost[:] = 0.0
    else:
        cost[int(np.argmin(np.abs(v - v_start)))] = 0.0
    back = np.zeros((n_k, n_v), dtype=np.int64)
    vi, vj = v[:, None], v[None, :]
    for k in range(n_k):
        ok = admissible[k][:, None] & admissible[k][None, :]
        ok &= (vi <= v_limit[k] + 1e-9) & (vj <= v_limit[k] + 1e-9)
        ok &= np.abs(vj**2 - vi**2) / (2 * ds[k]) <= a_max * (1 + 1e-9)
        step = time_weight * 2 * ds[k] / (vi + vj) + 0.5 * (energy[k][:, None] + energy[k][None, :])
        total = np.where(ok, cost[:, None] + step, inf)
        back[k] = np.argmin(total, axis=0)
        cost = total[back[k], np.arange(n_v)]
    if not np.any(np.isfinite(cost)):
        return None, inf, inf
    j = int(np.argmin(cost))
    path = [j]
    for k in range(n_k - 1, -1, -1):
        path.append(int(back[k][path[-1]]))
    path = np.array(path[::-1])
    vb = v[path]
    t = float(np.sum(2 * ds / (vb[:-1] + vb[1:])))
    return path, float(cost[j]), t


def smooth_profile(edges, vb, a_max: float, jerk_max: float, dt: float = 0.01):
    """The boundary speeds as ``(t, s, v, a)`` on a time grid, smoothed to the jerk limit."""
    ds = np.diff(edges)
    acc = (vb[1:] ** 2 - vb[:-1] ** 2) / (2 * ds)
    dur = 2 * ds / (vb[:-1] + vb[1:])
    tb = np.concatenate([[0.0], np.cumsum(dur)])
    t = np.arange(0.0, tb[-1] + dt / 2, dt)
    k = np.clip(np.searchsorted(tb, t, side="right") - 1, 0, ds.size - 1)
    v = vb[k] + acc[k] * (t - tb[k])
    tau = 2 * a_max / jerk_max
    m = max(1, int(round(tau / dt)))
    if m > 1:
        pad = np.concatenate([np.full(m, v[0]), v, np.full(m, v[-1])])
        c = np.concatenate([[0.0], np.cumsum(pad)])
        half = m // 2
        v = (c[m + half + 1: m + half + 1 + t.size] - c[half + 1: half + 1 + t.size]) / m
    a = np.gradient(v, dt)
    s = edges[0] + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    return t, s, v, a


def drive(road, vehicle, t, v, limits: PlanLimits, time_weight: float = 1.0):
    """One continuous simulation of a speed history ``v(t)`` (m/s, a table joined by PCHIP)
    over the road: the measures, the cost ``J = w_t T + D`` and the check of every constraint
    at every RK4 step (nothing decimated: a constraint touched for one step fails).

    The acceleration and the jerk are the table's (``numpy.gradient`` of ``v``, then of ``a``,
    over ``t``); the speed limit is checked on the table (PCHIP never overshoots it) and at
    every step; the body's peak acceleration, the tyre loads and the stops at every step.
    ``D`` is the energy of the seat's Wk-weighted acceleration, the record zero-padded to at
    least twice its length (the next fast FFT length) so that the weighting is a linear filter.
    """
    out, sig, hist = pass_cost(road, vehicle, t, v, limits, time_weight)
    if out["status"] != "ok":
        return out, None
    from ridechaos.comfort._road import pass_measures

    th, y, s, vv = hist
    out.update(pass_measures(th, y, s, vv, vehicle, road, signals=sig))
    bad = (np.abs(sig["a_body"]) > limits.peak_accel_g * vehicle.g) | np.any(
        sig["ratio"] <= limits.min_load_ratio, axis=1)  # fmt: skip
    if not limits.allow_stops:
        bad |= np.any(sig["on_stop"], axis=1)
    trace = {"t": th, "s": s, "v": vv, "a_body": sig["a_body"], "load_ratio": sig["ratio"],
             "violation": bad}  # fmt: skip
    return out, trace


_WEIGHTS: dict = {}


def _discomfort(a_seat, fs: float) -> float:
    """``D``: the energy (m^2/s^3) of the Wk-weighted seat acceleration ``a_seat`` sampled at
    ``fs`` Hz, filtered through its spectrum with the record zero-padded to at least twice its
    length."""
    from scipy.fft import irfft, next_fast_len, rfft

    from ridechaos.comfort._iso2631 import weighting

    n = next_fast_len(2 * a_seat.size, real=True)
    key = (n, fs)
    if key not in _WEIGHTS:
        _WEIGHTS.clear()
        _WEIGHTS[key] = weighting(np.fft.rfftfreq(n, d=1.0 / fs), "Wk")
    aw = irfft(rfft(a_seat, n=n) * _WEIGHTS[key], n=n)[: a_seat.size]
    return float(np.sum(aw * aw) / fs)


def pass_cost(road, vehicle, t, v, limits: PlanLimits, time_weight: float = 1.0):
    """The core of :func:`drive` (cost and constraints, no comfort measures):
    ``(out, signals, (t, y, s, v) of every step)``."""
    from ridechaos.comfort._road import pass_signals
    from ridechaos.integrate import Numerics, simulate_history
    from ridechaos.speed import SpeedTable

    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    prof = SpeedTable(t=tuple(t), v=tuple(v))
    hist = simulate_history(prof, vehicle, road, Numerics(), decimate=1)
    status = hist.attrs["status"]
    th = hist["time"].values
    y = hist["state"].values
    s = hist["position"].values
    vv = hist["speed"].values
    out = {"status": status, "time_s": float(prof.duration)}
    if status != "ok":
        from ridechaos.integrate._roads import explain_divergence

        out["reason"] = explain_divergence(th, y, vehicle)
        return out, None, None
    sig = pass_signals(y, s, vv, vehicle, road)
    discomfort = _discomfort(sig["a_seat"], 1.0 / float(np.median(np.diff(th))))
    a_body, ratio = sig["a_body"], sig["ratio"]
    acc_t = np.gradient(v, t)
    jerk = np.gradient(acc_t, t)
    g = vehicle.g
    length = road.end + vehicle.wheelbase - road.start
    v_top = max(float(np.max(v)), float(np.max(vv)))
    n_stop = int(np.count_nonzero(np.any(sig["on_stop"], axis=1)))
    # (value, limit, holds): the limits' tolerances are rounding's, 1e-9 (speed), 1e-6 (a, jerk)
    cons = {
        "speed_limit": (ms_to_kmh(v_top), limits.v_max_kmh,
                        ms_to_kmh(v_top) <= limits.v_max_kmh * (1 + 1e-9)),
        "acceleration": (float(np.max(np.abs(acc_t))), limits.a_max,
                         float(np.max(np.abs(acc_t))) <= limits.a_max * (1 + 1e-6)),
        "jerk": (float(np.max(np.abs(jerk))), limits.jerk_max,
                 float(np.max(np.abs(jerk))) <= limits.jerk_max * (1 + 1e-6)),
        "peak_acceleration": (float(np.max(np.abs(a_body))) / g, limits.peak_accel_g,
                              bool(np.all(np.abs(a_body) <= limits.peak_accel_g * g))),
        "tyre_load": (float(np.min(ratio)), limits.min_load_ratio,
                      bool(np.all(ratio > limits.min_load_ratio))),
        "stops": (float(n_stop), 0.0, bool(limits.allow_stops or n_stop == 0)),
        "road_covered": (float(s[-1] - road.start), length,
                         bool(s[-1] - road.start >= length - 1e-6)),
    }  # fmt: skip
    out["discomfort_D"] = discomfort
    out["time_weight"] = float(time_weight)
    out["cost_J"] = float(time_weight * prof.duration + discomfort)
    out["rk4_steps"] = int(th.size - 1)
    out["constraints"] = {k: {"value": float(val), "limit": float(lim), "ok": bool(ok)}
                          for k, (val, lim, ok) in cons.items()}  # fmt: skip
    out["checks"] = {k: c["ok"] for k, c in out["constraints"].items()}
    out["all_constraints_hold"] = all(out["checks"].values())
    out["min_load_ratio"] = float(np.min(ratio))
    return out, sig, (th, y, s, vv)


def plan_speed(road, vehicle: Vehicle = Vehicle(), limits: PlanLimits = PlanLimits(),
               grid: PlanGrid = PlanGrid(), time_weight: float = 1.0,
               v_start_kmh: float | None = None, check: bool = True,
               time_budget: float | None = None, refine: bool = True,
               refine_sweeps: int = 3) -> dict:  # fmt: skip
    """Plan the speed over ``road`` (a ``RoadProfile``): see the module's docstring.

    With ``time_budget`` (s), the time weight is raised from ``time_weight`` to the smallest
    value whose grid optimum arrives within the budget (a larger weight never lengthens the
    trip, so a bisection on it finds that value); the weight used is returned.

    Returns a dict with the plan (``t``, ``s``, ``v`` (m/s), ``a_x``), the grid solution
    (boundary positions and speeds), its cost and time, and with ``check`` the continuous
    simulation's figures and constraint checks (``final``).

    Raises
    ------
    NoAdmissiblePlan
        When no profile on the grid satisfies the limits (the message says where and why).
    """
    if not (math.isfinite(time_weight) and time_weight > 0):
        raise ValueError(f"time_weight must be a finite number > 0, got {time_weight!r}")
    grid_note = None
    edges, v, energy, ok, why = stretch_table(road, vehicle, limits, grid)
    vlim = np.full(edges.size - 1, kmh_to_ms(limits.v_max_kmh))
    v0 = kmh_to_ms(v_start_kmh) if v_start_kmh is not None else None
    path, cost, t_grid = dp_plan(edges, v, energy, ok, time_weight, limits.a_max, vlim, v0)
    if path is not None and time_budget is not None:
        if not (math.isfinite(time_budget) and time_budget > 0):
            raise ValueError(f"time_budget must be a finite number > 0 s, got {time_budget!r}")
        if t_grid > time_budget:
            w_lo, w_hi = time_weight, time_weight
            while True:
                w_hi *= 4.0
                path_hi, _, t_hi = dp_plan(edges, v, energy, ok, w_hi, limits.a_max, vlim, v0)
                if t_hi <= time_budget:
                    break
                if w_hi > 1e12:
                    raise NoAdmissiblePlan(
                        f"the fastest admissible profile takes {t_hi:.2f} s, more than the "
                        f"time budget of {time_budget:g} s; raise --v-max or --time-budget")
            for _ in range(40):
                w_mid = math.sqrt(w_lo * w_hi)
                _, _, t_mid = dp_plan(edges, v, energy, ok, w_mid, limits.a_max, vlim, v0)
                if t_mid <= time_budget:
                    w_hi = w_mid
                else:
                    w_lo = w_mid
                if w_hi / w_lo < 1.001:
                    break
            time_weight = w_hi
            path, cost, t_grid = dp_plan(edges, v, energy, ok, time_weight, limits.a_max, vlim,
                                         v0)  # fmt: skip
    if path is None:
        dead = np.nonzero(~np.any(ok, axis=1))[0]
        if dead.size:
            k = int(dead[0])
            reasons = sorted(set(why[k]) - {""})
            raise NoAdmissiblePlan(
                f"no speed from {limits.v_min_kmh:g} to {limits.v_max_kmh:g} km/h is admissible "
                f"on the stretch {edges[k]:.0f}-{edges[k + 1]:.0f} m ({', '.join(reasons)}); "
                "lower --v-min, or relax --peak-accel / --min-load")  # fmt: skip
        # the grid or the limit? The DP can only change speed by whole steps of dv within one
        # stretch; try the speed step halved (twice): a profile found there means the grid was
        # the cause, and the plan goes on with it
        finer = grid
        for _ in range(2):
            finer = PlanGrid(grid.ds, finer.dv_kmh / 2, grid.record_rate)
            edges, v, energy, ok, why = stretch_table(road, vehicle, limits, finer)
            path, cost, t_grid = dp_plan(edges, v, energy, ok, time_weight, limits.a_max, vlim,
                                         v0)  # fmt: skip
            if path is not None:
                step = _smallest_change(v, grid.dv_kmh, grid.ds)
                grid_note = (f"no profile on --dv {grid.dv_kmh:g} km/h: with --ds {grid.ds:g} m "
                             f"one speed step needs up to {step:.2f} m/s^2 (--a-max "
                             f"{limits.a_max:g}); planned with --dv {finer.dv_kmh:g}")
                grid = finer
                break
        else:
            raise NoAdmissiblePlan(
                f"no speed profile joins the admissible speeds within --a-max {limits.a_max:g} "
                f"m/s^2, on --dv {grid.dv_kmh:g} km/h nor on {finer.dv_kmh:g} km/h (the grid "
                "is not the cause): raise --a-max, or relax the limits that fix the speeds "
                "(--v-start, --peak-accel, --min-load)")  # fmt: skip
    vb = v[path]
    t, s, vs, a = smooth_profile(edges, vb, limits.a_max, limits.jerk_max)
    repairs = 0
    final = trace = None
    if check:
        # the grid's verdicts come from constant-speed passes and the smoothing lifts a speed
        # minimum a little: where the continuous pass breaks a constraint, the grid speed chosen
        # there (and all above it) is struck off for the stretches around, and the plan is made
        # again, until the continuous pass holds (at most 8 times)
        final, trace = drive(road, vehicle, t, vs, limits, time_weight)
        while (final["status"] != "ok" or not final["all_constraints_hold"]) and repairs < 8:
            if trace is None:
                bad_s = s[np.argmax(vs)] if final["status"] != "ok" else None
                hit = np.array([bad_s]) if bad_s is not None else np.array([])
            else:
                hit = trace["s"][trace["violation"]]
            if hit.size == 0:
                break
            ks = np.unique(np.clip(np.searchsorted(edges, hit, side="right") - 1, 0,
                                   edges.size - 2))  # fmt: skip
            for k in ks:
                for kk in range(max(0, k - 2), min(edges.size - 1, k + 1)):
                    cap = min(vb[kk], vb[kk + 1])
                    ok[kk] &= v < cap - 1e-9
            path, cost, t_grid = dp_plan(edges, v, energy, ok, time_weight, limits.a_max,
                                         vlim, v0)  # fmt: skip
            if path is None:
                raise NoAdmissiblePlan("no speed profile on the grid passes the continuous check "
                                       "(the constraints break even at the lowest speeds "
                                       "around " + ", ".join(f"{edges[k]:.0f} m" for k in ks)
                                       + "); relax the limits or lower --v-min")  # fmt: skip
            vb = v[path]
            t, s, vs, a = smooth_profile(edges, vb, limits.a_max, limits.jerk_max)
            final, trace = drive(road, vehicle, t, vs, limits, time_weight)
            repairs += 1
    refinement = None
    if check and refine and final["status"] == "ok" and final["all_constraints_hold"]:
        from ridechaos.plan._refine import refine_plan

        got = refine_plan(road, vehicle, limits, t, vs, time_weight, v0,
                          max_sweeps=refine_sweeps)  # fmt: skip
        refinement = {"grid_plan": _figures(final), "accepted": False}
        if got is not None:
            t2, v2, fin2, info = got
            refinement.update(info)
            refinement["refined"] = _figures(fin2)
            fits = time_budget is None or fin2["time_s"] <= time_budget
            if fin2["all_constraints_hold"] and fin2["cost_J"] < final["cost_J"] and fits:
                from ridechaos.speed import SpeedTable

                refinement["accepted"] = True
                t, vs = t2, v2
                a = np.gradient(vs, t)
                final, trace = drive(road, vehicle, t, vs, limits, time_weight)
    if check:
        from ridechaos.speed import SpeedTable

        # the positions of the driven table (PCHIP), as the final check drives it
        s = road.start + SpeedTable(t=tuple(t), v=tuple(vs)).position(t)
    result = {
        "refinement": refinement,
        "limits": asdict(limits), "grid": asdict(grid), "time_weight": time_weight,
        "boundaries_m": edges, "boundary_speed_kmh": ms_to_kmh(vb), "grid_cost": cost,
        "grid_time_s": t_grid, "t": t, "s": s, "v": vs, "a_x": a,
        "active": [str(w) for w in _active(edges, vb, v, ok, why, limits)],
        "repairs": repairs, "speeds_kmh": ms_to_kmh(v), "time_budget_s": time_budget,
        "grid_note": grid_note,
    }  # fmt: skip
    if check:
        result["final"] = final
        result["trace"] = trace
    return result


def _smallest_change(v, dv_kmh, ds) -> float:
    """The largest, over the grid speeds ``v`` (m/s), of the acceleration (m/s^2) that one
    speed step ``dv_kmh`` within one stretch ``ds`` m needs."""
    dv = kmh_to_ms(dv_kmh)
    return float(np.max(((v + dv) ** 2 - v**2) / (2 * ds)))


def _figures(fin) -> dict:
    keys = ("cost_J", "time_s", "discomfort_D", "a_w_seat", "vdv_seat",
            "peak_body_acceleration_g", "min_load_ratio", "all_constraints_hold")  # fmt: skip
    return {k: fin[k] for k in keys if k in fin}


def _active(edges, vb, v, ok, why, limits):
    """Per stretch: which constraint holds the speed down ("speed limit", or the reason the next
    grid speed up is refused)."""
    out = []
    vmax = kmh_to_ms(limits.v_max_kmh)
    for k in range(edges.size - 1):
        vk = min(vb[k], vb[k + 1])
        if vk >= vmax - 1e-9:
            out.append("speed limit")
            continue
        i = int(np.argmin(np.abs(v - vk)))
        up = why[k][i + 1] if i + 1 < v.size else ""
        out.append(up or "comfort / acceleration")
    return out
