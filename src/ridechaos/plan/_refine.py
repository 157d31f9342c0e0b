"""The refinement of the grid plan on the real pass: jerk-limited profiles built from a few
parameters per hump, their cost ``J`` taken from one continuous simulation each.

A profile of this family (``docs/planning.md``, "Refinement") drives at a cruise speed, brakes
at a level ``A <= a_max`` with the jerk at ``j_max`` in the ramps to a crossing speed ``v_x``
reached at a position ``b``, holds ``v_x`` up to a position ``e``, then changes speed at a level
``B <= a_max`` (jerk at ``j_max`` again) to the next cruise speed; per hump zone (humps closer
than ``MERGE_GAP`` m form one zone) the six numbers ``(b, e, v_x, A, B, c)``. The acceleration
and jerk limits hold by construction; the speed limit by the bounds; the body, tyre and stop
constraints are checked on the whole pass, at every RK4 step.
"""

from __future__ import annotations

import math

import numpy as np

# hump zones closer than this are one zone: no room to brake and re-accelerate between them
MERGE_GAP = 10.0
# sample spacing of the profile's table (s)
SAMPLE_DT = 0.01


def speed_change(dv: float, a: float, j: float) -> list[tuple[float, float]]:
    """The ``(duration, jerk)`` phases of the shortest speed change by ``dv`` (m/s) with the
    acceleration at most ``a`` (m/s^2) and the jerk at most ``j`` (m/s^3): a trapezoid of the
    acceleration (jerk ramps, a hold at ``a``) or, for a small change, a triangle."""
    m = abs(dv)
    if m < 1e-12:
        return []
    sg = 1.0 if dv > 0 else -1.0
    if m >= a * a / j:
        tr = a / j
        return [(tr, sg * j), ((m - a * a / j) / a, 0.0), (tr, -sg * j)]
    tr = math.sqrt(m / j)
    return [(tr, sg * j), (tr, -sg * j)]


class Phases:
    """A speed history as constant-jerk phases, built forward from ``(s0, v0)`` at rest in
    acceleration."""

    def __init__(self, s0: float, v0: float):
        self.rows = []  # (t0, duration, s0, v0, a0, jerk)
        self.t, self.s, self.v, self.a = 0.0, float(s0), float(v0), 0.0

    def add(self, duration: float, jerk: float) -> None:
        if duration <= 0:
            return
        t, s, v, a = self.t, self.s, self.v, self.a
        self.rows.append((t, duration, s, v, a, jerk))
        self.s = s + v * duration + a * duration**2 / 2 + jerk * duration**3 / 6
        self.v = v + a * duration + jerk * duration**2 / 2
        self.a = a + jerk * duration
        self.t = t + duration

    def change(self, v_to: float, a: float, j: float) -> None:
        for d, jk in speed_change(v_to - self.v, a, j):
            self.add(d, jk)
        self.v, self.a = float(v_to), 0.0  # the phases end there; no rounding drift

    def distance_of_change(self, v_to: float, a: float, j: float) -> float:
        probe = Phases(0.0, self.v)
        probe.change(v_to, a, j)
        return probe.s

    def cruise_to(self, s_target: float) -> bool:
        """Hold the speed until ``s_target``; False when already past it."""
        gap = s_target - self.s
        if gap < -1e-9:
            return False
        self.add(gap / self.v, 0.0)
        self.s = max(self.s, s_target)
        return True

    def sample(self, s_end: float, dt: float = SAMPLE_DT):
        """``(t, v)`` at uniform times (spacing at most ``dt``) from 0 to the time the front axle
        reaches ``s_end`` (the history is held at its last speed beyond the last phase)."""
        from scipy.optimize import brentq

        if self.s < s_end:
            self.add((s_end - self.s) / self.v + 1.0, 0.0)
        rows = np.array(self.rows)
        t0, dur, s0, v0, a0, jk = rows.T
        s1 = s0 + v0 * dur + a0 * dur**2 / 2 + jk * dur**3 / 6
        i = int(np.searchsorted(s1, s_end))
        i = min(i, rows.shape[0] - 1)

        def pos(tau):
            return s0[i] + v0[i] * tau + a0[i] * tau**2 / 2 + jk[i] * tau**3 / 6 - s_end

        tau = brentq(pos, 0.0, dur[i], xtol=1e-13) if pos(0.0) < 0 else 0.0
        t_end = t0[i] + tau
        n = int(math.ceil(t_end / dt - 1e-9)) + 1
        t = np.linspace(0.0, t_end, max(n, 2))
        k = np.clip(np.searchsorted(t0, t, side="right") - 1, 0, rows.shape[0] - 1)
        u = t - t0[k]
        v = v0[k] + a0[k] * u + jk[k] * u**2 / 2
        return t, v


def hump_zones_merged(road, vehicle, gap: float = MERGE_GAP):
    """The road's hump zones (``_compare.hump_zones``), those closer than ``gap`` m joined."""
    from ridechaos.plan._compare import hump_zones

    out = []
    for a, b in hump_zones(road):
        if out and a - out[-1][1] < gap:
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out


def dip_profile(params, zones, s0, s_end, v0, a_max, j_max, wheelbase):
    """The family's profile for ``params`` (one row ``(b, e, v_x, A, B, c)`` per zone; ``v0``
    the cruise speed before the first zone): ``(t, v)`` or ``None`` when the phases overlap
    (a brake would have to start before the previous change ends)."""
    ph = Phases(s0, v0)
    for (b, e, vx, A, B, c) in params:
        d = ph.distance_of_change(vx, A, j_max)
        if not ph.cruise_to(b - d):
            return None
        ph.change(vx, A, j_max)
        if not ph.cruise_to(max(e, ph.s)):
            return None
        ph.change(c, B, j_max)
    if ph.s > s_end + 50.0:
        return None
    return ph.sample(s_end)


class DipFamily:
    """Maps the optimiser's unit cube to the family's parameters, for one road and limits."""

    def __init__(self, road, vehicle, limits, v_start=None, zones=None):
        from ridechaos.units import kmh_to_ms

        self.zones = hump_zones_merged(road, vehicle) if zones is None else zones
        self.s0, self.s_end = road.start, road.end + vehicle.wheelbase
        self.wb = vehicle.wheelbase
        self.v_lo, self.v_hi = kmh_to_ms(limits.v_min_kmh), kmh_to_ms(limits.v_max_kmh)
        self.a_max, self.j_max = limits.a_max, limits.jerk_max
        self.v_start = v_start
        lo, hi = [], []
        if v_start is None:
            lo.append(self.v_lo)
            hi.append(self.v_hi)
        for za, zb in self.zones:
            lo += [za - 30.0, za, self.v_lo, 0.05 * self.a_max, 0.05 * self.a_max, self.v_lo]
            hi += [zb, zb + self.wb + 30.0, self.v_hi, self.a_max, self.a_max, self.v_hi]
        self.lo, self.hi = np.array(lo), np.array(hi)

    @property
    def size(self) -> int:
        return self.lo.size

    def params(self, x):
        p = self.lo + np.clip(x, 0.0, 1.0) * (self.hi - self.lo)
        v0 = self.v_start if self.v_start is None else float(self.v_start)
        if self.v_start is None:
            v0, p = float(p[0]), p[1:]
        return v0, p.reshape(-1, 6)

    def unit(self, v0, rows):
        p = np.asarray(rows, dtype=float).ravel()
        if self.v_start is None:
            p = np.concatenate([[v0], p])
        return (p - self.lo) / (self.hi - self.lo)

    def profile(self, x):
        v0, rows = self.params(x)
        return dip_profile(rows, self.zones, self.s0, self.s_end, v0, self.a_max, self.j_max,
                           self.wb)  # fmt: skip


def violation(fin) -> float:
    """How far a pass breaks its constraints (a sum of relative excesses; 0 when all hold)."""
    if fin["status"] != "ok":
        return math.inf
    total = 0.0
    for c in fin["constraints"].values():
        if c["ok"]:
            continue
        lim = abs(c["limit"]) if c["limit"] else 1.0
        total += 1e-3 + abs(c["value"] - c["limit"]) / lim
    return total


def refine_plan(road, vehicle, limits, t, v, time_weight=1.0, v_start=None, xtol=1e-3,
           ftol=1e-6, max_sweeps=3, max_evals=200):  # fmt: skip
    """Refine the grid plan ``(t, v)`` over the dip family by Nelder-Mead on the real pass.

    The start point takes, per zone, the grid plan's lowest speed over the zone (both axles),
    full braking and acceleration, the brake ending at the zone's start and the hold at the
    rear axle's leaving it, the grid plan's highest speed up to the next zone; where that
    breaks a constraint the crossing speeds are lowered 1 km/h at a time (up to 10 times).
    Each sweep minimises over one zone's six numbers at a time (the others held), the cost
    ``J`` plus a penalty of 1e3 (1 + the violation) for a pass that breaks a constraint, so the
    best point found always holds them; the sweeps stop when one improves ``J`` by less than
    ``ftol`` relative. Returns ``(t, v, fin, info)`` of the best profile, or ``None`` when the
    road has no hump zone or no start point holds the constraints.
    """
    from scipy.optimize import minimize

    from ridechaos.plan._planner import pass_cost

    fam = DipFamily(road, vehicle, limits, v_start)
    if not fam.zones:
        return None
    s = road.start + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    rows = []
    for d, (za, zb) in enumerate(fam.zones):
        on = (s >= za) & (s <= zb + fam.wb)
        vx = float(np.min(v[on])) if np.any(on) else float(np.min(v))
        nxt = fam.zones[d + 1][0] if d + 1 < len(fam.zones) else fam.s_end
        between = (s > zb + fam.wb) & (s < nxt)
        c = float(np.max(v[between])) if np.any(between) else vx
        rows.append([za, zb + fam.wb, vx, limits.a_max, limits.a_max, max(c, vx)])
    v0 = float(v[0]) if v_start is None else float(v_start)
    rows = np.array(rows)
    n_evals = [0]
    cache = {}

    def cost(x):
        key = tuple(np.round(np.clip(x, 0, 1), 12))
        if key in cache:
            return cache[key][0]
        n_evals[0] += 1
        prof = fam.profile(x)
        if prof is None:
            out = (1e9, None)
        else:
            fin, _, _ = pass_cost(road, vehicle, prof[0], prof[1], limits, time_weight)
            bad = violation(fin)
            if not math.isfinite(bad):
                out = (1e9, None)
            else:
                j = fin["cost_J"] + (0.0 if bad == 0 else 1e3 * (1.0 + bad))
                out = (j, (prof, fin))
        cache[key] = out
        return out[0]

    x = None
    for _ in range(11):
        trial = np.clip(fam.unit(v0, rows), 0.0, 1.0)
        if cost(trial) < 1e3:
            x = trial
            break
        rows[:, 2] = np.maximum(rows[:, 2] - 1 / 3.6, fam.v_lo)
    if x is None:
        return None
    j_best = cost(x)
    sweeps = 0
    for _ in range(max_sweeps):
        sweeps += 1
        j_before = j_best
        for d in range(len(fam.zones)):
            idx = np.arange(6 * d, 6 * d + 6) + (1 if v_start is None else 0)
            if v_start is None and d == 0:
                idx = np.concatenate([[0], idx])

            def sub(y, idx=idx, base=x):
                xx = base.copy()
                xx[idx] = y
                return cost(xx)

            y0 = x[idx]
            simplex = [y0]
            for q in range(idx.size):
                y = y0.copy()
                y[q] = y[q] - 0.1 if y[q] > 0.5 else y[q] + 0.1
                simplex.append(y)
            r = minimize(sub, y0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * idx.size,
                         options={"initial_simplex": np.array(simplex), "xatol": xtol,
                                  "fatol": ftol * abs(j_best), "maxfev": max_evals})  # fmt: skip
            if r.fun < j_best:
                x = x.copy()
                x[idx] = np.clip(r.x, 0.0, 1.0)
                j_best = cost(x)
        if j_before - j_best <= ftol * abs(j_before):
            break
    _, (prof, fin) = cache[tuple(np.round(np.clip(x, 0, 1), 12))]
    v0b, rows_b = fam.params(x)
    info = {"evaluations": n_evals[0], "sweeps": sweeps, "zones": fam.zones,
            "v_cruise_start": v0b, "parameters": rows_b.tolist()}  # fmt: skip
    return prof[0], prof[1], fin, info
