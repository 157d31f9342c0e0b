"""The planned profile against what people drive today, each by one continuous simulation."""

from __future__ import annotations

import numpy as np

from ridechaos.units import kmh_to_ms


def hump_zones(road, threshold: float = 0.005):
    """``(start, end)`` of the stretches where the road leaves its base level by more than
    ``threshold`` m (the humps of a hump road)."""
    up = np.abs(road.z) > threshold
    edges = np.flatnonzero(np.diff(up.astype(int)))
    zones, start = [], None
    for i in edges:
        if up[i + 1]:
            start = road.s[i]
        elif start is not None:
            zones.append((float(start), float(road.s[i + 1])))
            start = None
    return zones


def _constant(road, vehicle, v, v_start=None, a_max=2.0, jerk_max=2.5):
    """A constant speed ``v`` (m/s) over the road; from ``v_start`` the car first changes to
    it at ``a_max`` with the jerk at ``jerk_max`` (the shortest such change)."""
    from ridechaos.plan._refine import Phases

    ph = Phases(road.start, v if v_start is None else v_start)
    ph.change(v, a_max, jerk_max)
    return ph.sample(road.end + vehicle.wheelbase)


def decelerate_recipe(road, vehicle, v_max, v_hump, a_max, dt=0.01, v_start=None):
    """The paper's recipe: drive at ``v_max``, brake at ``a_max`` to ``v_hump`` before each
    hump, hold it until the rear axle is over, accelerate at ``a_max`` after; from ``v_start``
    the car first accelerates at ``a_max`` (or brakes) to ``v_max``."""
    s = np.linspace(road.start, road.end + vehicle.wheelbase, 20001)
    cap = np.full(s.size, v_max)
    if v_start is not None:
        v0 = min(v_start, v_max)
        cap = np.minimum(cap, np.sqrt(v0**2 + 2 * a_max * (s - road.start)))
    for a, b in hump_zones(road):
        hold = (s >= a) & (s <= b + vehicle.wheelbase)
        cap[hold] = v_hump
        before = s < a
        cap[before] = np.minimum(cap[before], np.sqrt(v_hump**2 + 2 * a_max * (a - s[before])))
        after = s > b + vehicle.wheelbase
        lim = np.sqrt(v_hump**2 + 2 * a_max * (s[after] - b - vehicle.wheelbase))
        cap[after] = np.minimum(cap[after], lim)
    # speed along s -> along t
    ds = np.diff(s)
    tt = np.concatenate([[0.0], np.cumsum(2 * ds / (cap[1:] + cap[:-1]))])
    t = np.linspace(0.0, tt[-1], int(np.ceil(tt[-1] / dt)) + 1)
    return t, np.interp(t, tt, cap)


def compare(road, vehicle, plan: dict, limits, best_constant_kmh=None, v_start=None,
            time_weight=1.0) -> list[dict]:  # fmt: skip
    """One row per strategy: ``J``, time, a_w, VDV, peak acceleration, smallest tyre load, and
    whether every constraint held (the planned profile's row is its final check). Every row
    starts where the plan starts: at ``v_start`` (km/h) when given, changing from it at
    ``a_max`` with the jerk limit."""
    from ridechaos.plan._planner import drive

    v_max = kmh_to_ms(limits.v_max_kmh)
    v0 = None if v_start is None else kmh_to_ms(v_start)
    rows = []

    def row(name, t, v):
        fin, _ = drive(road, vehicle, t, v, limits, time_weight)
        return _row(name, fin)

    def constant(v):
        return _constant(road, vehicle, v, v0, limits.a_max, limits.jerk_max)

    rows.append(_row("planned", plan["final"]))
    rows.append(row(f"constant {limits.v_max_kmh:g} km/h (the limit)", *constant(v_max)))
    if best_constant_kmh is not None:
        rows.append(row(f"constant {best_constant_kmh:g} km/h (best admissible constant)",
                        *constant(kmh_to_ms(best_constant_kmh))))  # fmt: skip
    v_hump = min(kmh_to_ms(20.0), v_max)
    rows.append(row("decelerate to 20 km/h before each hump",
                    *decelerate_recipe(road, vehicle, v_max, v_hump, limits.a_max,
                                       v_start=v0)))  # fmt: skip
    return rows


def _row(name, fin):
    if fin["status"] != "ok":
        return {"strategy": name, "status": fin["status"], "reason": fin.get("reason", "")}
    return {"strategy": name, "status": "ok", "cost_J": fin["cost_J"], "time_s": fin["time_s"],
            "a_w": fin["a_w_seat"],
            "vdv": fin["vdv_seat"], "peak_g": fin["peak_body_acceleration_g"],
            "min_load_ratio": fin["min_load_ratio"],
            "constraints_hold": fin["all_constraints_hold"],
            "broken": [k for k, ok in fin["checks"].items() if not ok]}  # fmt: skip


def best_constant(road, vehicle, limits, grid, time_weight) -> float | None:
    """The admissible constant speed of the planner's grid with the lowest cost (time and
    discomfort as the planner weighs them): the ``advise`` answer for this road."""
    from ridechaos.plan._planner import stretch_table

    edges, v, energy, ok, _ = stretch_table(road, vehicle, limits, grid)
    dist = edges[-1] - edges[0]
    cost = time_weight * dist / v + energy.sum(axis=0)
    cost = np.where(np.all(ok, axis=0), cost, np.inf)
    if not np.any(np.isfinite(cost)):
        return None
    from ridechaos.units import ms_to_kmh

    return float(np.round(ms_to_kmh(v[int(np.argmin(cost))]), 6))
