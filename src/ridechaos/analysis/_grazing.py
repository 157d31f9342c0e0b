"""Grazings of impact surfaces on a generic branch, located from the side where the orbit does
not impact (``docs/orbits.md``, "Events and grazing on a generic branch")."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ridechaos.analysis._splitmap import _interior_max, _step_split, rk4_map_events


def _impact_grazings(br, found, locate, evaluate, ptol):
    """Grazings of impact surfaces, located from the side where the orbit does not impact.

    There the orbit is an orbit of the field without the impact, and the grazing is where the
    largest value of the surface's function along it reaches zero: a smooth function of the
    parameter, found by regula falsi to ``ptol``. (On the impacting side the multipliers grow
    without bound as the impact velocity goes to zero, so neither bisection on the branch nor
    the continuation itself gets close: the continuation stalls just short of the grazing.)
    Replaces the located point of a grazing found between two branch points, and adds the one
    at the branch's end when the continuation stalls there."""
    from ridechaos.analysis._orbits import sorted_multipliers  # (it imports this module)
    for b in found:
        if b["kind"] != "grazing":
            continue
        i, j = b["between_points"]
        got = locate(br.points[i], br.parameter[i], br.points[j], br.parameter[j],
                     br.events[i], br.events[j], ptol)  # fmt: skip
        if got is not None:
            p, y, before, after = got
            mu = sorted_multipliers(evaluate(y, p)[1])
            b.update(parameter=float(p), point=[float(v) for v in y], located=True,
                     events_before=before, events_after=after,
                     multipliers=[[float(z.real), float(z.imag)] for z in mu])  # fmt: skip
    k = len(br.parameter) - 1
    if br.reached or k < 1 or not br.events:
        return
    ahead = br.parameter[k] + 4.0 * (br.parameter[k] - br.parameter[k - 1]) + np.sign(
        br.parameter[k] - br.parameter[k - 1]) * 100 * ptol  # fmt: skip
    got = locate(br.points[k], br.parameter[k], br.points[k], ahead, br.events[k], None, ptol)
    if got is not None:
        p, y, before, after = got
        mu = sorted_multipliers(evaluate(y, p)[1])
        found.append({"kind": "grazing", "parameter": float(p), "point": [float(v) for v in y],
                      "multipliers": [[float(z.real), float(z.imag)] for z in mu],
                      "between_points": [k, k], "located": True, "ends_branch": True,
                      "events_before": before, "events_after": after})  # fmt: skip


def _trajectory_max(system, virtual, y, period, steps, n, k):
    """The largest value of surface ``k`` of ``system`` along the orbit of ``virtual`` from
    ``y`` over ``n`` periods: the grid's largest, and inside the two steps beside it where
    the rate changes sign (as the split map finds it, :func:`_interior_max`)."""
    n_sw = system.n_switches(0.0, y)
    h = period / steps
    zs = [np.array(y, dtype=float)]
    for i in range(n * steps):
        zs.append(_step_split(virtual, i * h, zs[-1], None, h)[0])
    g = [system.surfaces(i * h, z)[k] for i, z in enumerate(zs)]
    i = int(np.argmax(g))
    best = g[i]
    for a in (i - 1, i):
        if 0 <= a < n * steps:
            top = _interior_max(system, a * h, zs[a], h, k, n_sw)
            if top is not None:
                best = max(best, top[1])
    return float(best)


def _ode_impact_grazing(family, period_of, steps, n):
    """The locator :func:`_impact_grazings` uses for a generic family with impact surfaces."""

    def locate(ya, pa, yb, pb, ev_a, ev_b, ptol):
        from ridechaos.analysis._orbits import _ode_evaluator, newton  # (it imports this module)

        ev_a, ev_b = tuple(ev_a), (None if ev_b is None else tuple(ev_b))
        sys_a = family(pa)
        n_sw = sys_a.n_switches(0.0, ya)
        if ev_b is not None and any(ev_a[k] and not ev_b[k] for k in range(n_sw, len(ev_a))):
            ya, pa, yb, pb, ev_a, ev_b = yb, pb, ya, pa, ev_b, ev_a  # start where it does not impact
        cands = [k for k in range(n_sw, len(ev_a))
                 if ev_a[k] == 0 and (ev_b is None or ev_b[k] > 0)]  # fmt: skip
        if not cands:
            return None

        def virtual(p):
            return replace(family(p), impacts=None, reset=None)

        ev_v = _ode_evaluator(virtual, period_of, steps, n)

        def clearance(p, y_guess):
            y, _, _, ok, _, _ = newton(ev_v, y_guess, p, tol=1e-12)
            if not ok:
                return None, None
            sys_p = family(p)
            return y, max(_trajectory_max(sys_p, virtual(p), y, period_of(p), steps, n, k)
                          for k in cands)  # fmt: skip

        y_lo, g_lo = clearance(pa, ya)
        if g_lo is None or g_lo >= 0:
            return None
        lo, hi = pa, pb
        y_hi, g_hi = clearance(hi, ya)
        for _ in range(6):  # the stalled end: look further until the orbit would impact
            if g_hi is not None and g_hi > 0:
                break
            hi = pa + 2.0 * (hi - pa)
            y_hi, g_hi = clearance(hi, y_lo)
        if g_hi is None or g_hi <= 0:
            return None
        side = 0
        p, y = lo, y_lo
        for _ in range(100):
            p = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            y, g = clearance(p, y_lo)
            if g is None:
                return None
            if g == 0 or abs(hi - lo) < ptol:
                break
            if g < 0:
                lo, y_lo, g_lo = p, y, g
                if side == -1:
                    g_hi *= 0.5
                side = -1
            else:
                hi, y_hi, g_hi = p, y, g
                if side == 1:
                    g_lo *= 0.5
                side = 1
            if abs(g) < 1e-14:
                break
        # the signature beyond: the non-impacting orbit continued past the grazing, with the
        # impacts on (at the bracket's far end; on the near end it is the branch point's)
        after = rk4_map_events(family(hi), y_hi, 0.0, period_of(hi), steps, n)
        return p, y, ev_a, after

    return locate
