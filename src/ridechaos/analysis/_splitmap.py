"""The split RK4 map of a piecewise-smooth forced ODE and its exact derivative.

Each RK4 step is cut at the located crossings of the system's switching surfaces (kinks) and
impact surfaces (resets), so every sub-step integrates one smooth field; the tangent is the exact
derivative of that discrete map, the crossing times' dependence on the state included
(``docs/orbits.md``, "The generic layer"). The shooting, continuation and detection code of
:mod:`ridechaos.analysis._orbits` works on this map.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ridechaos.analysis._systems import ODESystem


def _illinois(fun, f_lo, f_hi, tol=1e-14, max_iter=80):
    """The zero in (0, 1) of ``fun`` (``f_lo = fun(0)`` and ``f_hi = fun(1)`` of opposite signs)
    by the Illinois method, to ``tol`` in the bracket's width."""
    lo, hi, side = 0.0, 1.0, 0
    th = 0.5
    for _ in range(max_iter):
        th = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < th < hi:
            th = 0.5 * (lo + hi)
        f = fun(th)
        if f == 0 or hi - lo < tol:
            break
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = th, f
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = th, f
            if side == 1:
                f_lo *= 0.5
            side = 1
    return th


def _rk4_stages(system, t, y, h):
    """One RK4 step of length ``h``: the new state and the stages ``(t_i, y_i, k_i)``."""
    k1 = system.rhs(t, y)
    y2 = y + 0.5 * h * k1
    k2 = system.rhs(t + 0.5 * h, y2)
    y3 = y + 0.5 * h * k2
    k3 = system.rhs(t + 0.5 * h, y3)
    y4 = y + h * k3
    k4 = system.rhs(t + h, y4)
    y_new = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y_new, ((t, y, k1), (t + 0.5 * h, y2, k2), (t + 0.5 * h, y3, k3), (t + h, y4, k4))


def _rk4_tangent(system, stages, h, m, tdot=None, hdot=None, on_switch=(False, None)):
    """The derivative of one RK4 step, applied to the columns of ``m``, and the stages'
    quadrature of ``tr J``.

    Each column is a direction in which the initial state moves by that column of ``m``, the
    step's start time by ``tdot`` and its length by ``hdot`` (both per column; None: zero).
    The stage Jacobians are taken where the stages are, on whichever side of a switch each
    falls: that is the map that is integrated.

    The quadrature of ``tr J`` (for the Liouville check) is of the flow's own side: when the
    sub-step starts on a switch (``on_switch[0]``) or ends on one (``on_switch[1]``, the
    located end state), its first or last Jacobian is taken a hair inside the sub-step,
    ``1e-9 h`` along the flow, from that end (a last stage can lie O(h^3) beyond the switch,
    and the rounding of a located state can put it on either side)."""
    (t1, y1, k1), (t2, y2, k2), (t3, y3, k3), (t4, y4, k4) = stages
    j1, j2 = system.jacobian(t1, y1), system.jacobian(t2, y2)
    j3, j4 = system.jacobian(t3, y3), system.jacobian(t4, y4)
    eps = 1e-9 * h
    tr1 = np.trace(system.jacobian(t1 + eps, y1 + eps * k1) if on_switch[0] else j1)
    tr4 = (np.trace(j4) if on_switch[1] is None
           else np.trace(system.jacobian(t4 - eps, on_switch[1] - eps * k4)))  # fmt: skip
    tr = h / 6.0 * (tr1 + 2 * np.trace(j2) + 2 * np.trace(j3) + tr4)
    if tdot is None and hdot is None:
        dk1 = j1 @ m
        dk2 = j2 @ (m + 0.5 * h * dk1)
        dk3 = j3 @ (m + 0.5 * h * dk2)
        dk4 = j4 @ (m + h * dk3)
        return m + h / 6.0 * (dk1 + 2 * dk2 + 2 * dk3 + dk4), tr
    c = m.shape[1]
    tdot = np.zeros(c) if tdot is None else np.asarray(tdot, dtype=float)
    hdot = np.zeros(c) if hdot is None else np.asarray(hdot, dtype=float)
    ft = [system.rhs_t(t1, y1), system.rhs_t(t2, y2), system.rhs_t(t3, y3), system.rhs_t(t4, y4)]
    half = tdot + 0.5 * hdot
    dk1 = j1 @ m + np.outer(ft[0], tdot)
    dk2 = j2 @ (m + np.outer(k1, 0.5 * hdot) + 0.5 * h * dk1) + np.outer(ft[1], half)
    dk3 = j3 @ (m + np.outer(k2, 0.5 * hdot) + 0.5 * h * dk2) + np.outer(ft[2], half)
    dk4 = j4 @ (m + np.outer(k3, hdot) + h * dk3) + np.outer(ft[3], tdot + hdot)
    m_new = (m + np.outer(k1 + 2 * k2 + 2 * k3 + k4, hdot / 6.0)
             + h / 6.0 * (dk1 + 2 * dk2 + 2 * dk3 + dk4))  # fmt: skip
    return m_new, tr


def _switch_fraction(system, t, y, h, g0, g1, k):
    """The fraction ``theta`` of the step at which surface ``k`` (of ``system.surfaces``)
    crosses zero, by the Illinois method on RK4 sub-steps of length ``theta h`` (to 1e-14)."""

    def g(th):
        return system.surfaces(t + th * h, _rk4_stages(system, t, y, th * h)[0])[k]

    return _illinois(g, g0[k], g1[k])


def _surface_rate(system, t, y, k, n_sw):
    """``d g_k / dt`` along the flow at ``(t, y)``."""
    gy, gt = system.surface_gradient(t, y, k, n_sw)
    return float(gy @ system.rhs(t, y) + gt)


def _interior_max(system, t, y, h, k, n_sw):
    """``(theta, g_k)`` at the largest value of surface ``k`` inside an RK4 step of length ``h``
    from ``(t, y)``, where its rate goes from positive to negative (located by the Illinois
    method on the rate along sub-steps of length ``theta h``); None when it does not. A
    surface reached and left within one step is crossed twice with no change of sign at the
    step's ends: without this, the split map would miss the impact, and would jump where a
    step's end first reaches the surface (the grazing would move with the grid)."""
    d0 = _surface_rate(system, t, y, k, n_sw)
    y1 = _rk4_stages(system, t, y, h)[0]
    d1 = _surface_rate(system, t + h, y1, k, n_sw)
    if not (d0 > 0 > d1):
        return None
    th = _illinois(lambda th: _surface_rate(system, t + th * h,
                                            _rk4_stages(system, t, y, th * h)[0], k, n_sw),
                   d0, d1)  # fmt: skip
    return th, float(system.surfaces(t + th * h, _rk4_stages(system, t, y, th * h)[0])[k])


def _may_reach(g0, gm, g1):
    """Whether the parabola through ``g0``, ``gm``, ``g1`` (at 0, 1/2, 1) peaks inside the
    step within its own variation of zero (a generous test: the exact one follows)."""
    a = 2.0 * (g0 + g1) - 4.0 * gm
    b = 4.0 * gm - 3.0 * g0 - g1
    if a >= 0:
        return False
    s = -b / (2 * a)
    if not 0.0 < s < 1.0:
        return False
    top = g0 + s * (b + a * s)
    return top > -(abs(g0 - gm) + abs(g1 - gm))


def _crossed(g0, g1, n_sw, entered):
    """Indices of the surfaces crossed between ``g0`` and ``g1``: a kink in either direction,
    an impact surface from negative to positive. ``entered``, ``(k, side)``: the sub-step
    starts on surface ``k``, just crossed into ``side`` (its value there is zero up to
    rounding), so it counts as on that side: only a second crossing, back, is one."""
    if entered is not None:
        g0 = g0.copy()
        g0[entered[0]] = entered[1] * 1e-300
    kink = (np.sign(g0) != np.sign(g1)) & (g0 != 0)
    impact = (g0 < 0) & (g1 > 0)
    return np.nonzero(np.where(np.arange(g0.size) < n_sw, kink, impact))[0]


def _step_split(system, t, y, m, h, counts=None, max_splits=16):
    """One RK4 step from ``t`` to ``t + h``, cut into sub-steps at the instants a switching
    function changes sign or an impact surface is reached (each sub-step integrates one smooth
    field), the state reset at impacts.

    The tangent ``m`` is the exact derivative of that discrete map: a sub-step that ends on a
    surface has a length that depends on the initial state (implicitly, through ``g = 0`` at
    its end), and the sub-steps after it start at a time that does; both enter the tangent
    (the implicit function theorem on the located crossing), and at an impact the reset's
    derivative. Without that term the tangent of a kink is only first-order accurate, since a
    stage that falls on the far side of a kink brings the other side's Jacobian with weight
    ``h / 6``. ``counts`` (optional, one per surface) is incremented at each crossing.
    Returns ``(y, m, tr J quadrature + log det of the flow's saltation at impacts, splits)``."""
    if not system.nonsmooth:
        y1, st = _rk4_stages(system, t, y, h)
        if m is None:
            return y1, None, 0.0, 0
        m1, tr = _rk4_tangent(system, st, h, m)
        return y1, m1, tr, 0
    t_end = t + h
    n = y.size
    n_sw = system.n_switches(t, y)
    tau = None if m is None else np.zeros(n)  # d(start time of the sub-step) / d y0
    moved = False  # the sub-step's start time depends on y0 (after a crossing)
    tr, splits, entered = 0.0, 0, None
    tc = t
    for it in range(max_splits + 1):
        rest = t_end - tc
        y1, st = _rk4_stages(system, tc, y, rest)
        k = None
        if it < max_splits:
            g0 = system.surfaces(tc, y)
            g1 = system.surfaces(t_end, y1)
            hit = _crossed(g0, g1, n_sw, entered)
            if entered is not None:
                # zero up to rounding on the surface just crossed: a value of the side entered
                # keeps the root finder's bracket on the crossing back, not on this one
                g0[entered[0]] = entered[1] * max(abs(g1[entered[0]]), 1e-300)
            ths = [_switch_fraction(system, tc, y, rest, g0, g1, j) for j in hit]
            near = [j for j in range(n_sw, g0.size)
                    if j not in hit and g0[j] < 0 and g1[j] < 0]  # fmt: skip
            if near:  # impact surfaces that the step may reach and leave: a parabola through
                # the ends and the midpoint's cubic Hermite estimate says which to look into
                mid = 0.5 * (y + y1) + rest / 8.0 * (st[0][2] - system.rhs(t_end, y1))
                gm = system.surfaces(tc + 0.5 * rest, mid)
                near = [j for j in near if _may_reach(g0[j], gm[j], g1[j])]
            for j in near:  # an impact surface reached and left within the step
                top = _interior_max(system, tc, y, rest, j, n_sw)
                if top is not None and top[1] > 0:
                    th_top = top[0]
                    g_top = system.surfaces(tc + th_top * rest,
                                            _rk4_stages(system, tc, y, th_top * rest)[0])  # fmt: skip
                    hit = np.append(hit, j)
                    ths.append(th_top * _switch_fraction(system, tc, y, th_top * rest, g0, g_top, j))
            if len(ths):
                k = int(hit[int(np.argmin(ths))])
                theta = min(ths)
        if k is None:
            if m is not None:
                if moved:
                    m, d_tr = _rk4_tangent(system, st, rest, m, tau, -tau, (True, None))
                else:
                    m, d_tr = _rk4_tangent(system, st, rest, m)
                tr += d_tr
            return y1, m, tr, splits
        hs = theta * rest
        ys, st = _rk4_stages(system, tc, y, hs)
        ts = tc + hs
        # a surface that changes sign on the way to that crossing and back before the step's
        # end (e.g. x = d around a maximum of x located at v = 0) is crossed first
        for _ in range(g0.size):
            gs = system.surfaces(ts, ys)
            earlier = [j for j in _crossed(g0, gs, n_sw, entered) if j != k]
            if not earlier:
                break
            ths = [_switch_fraction(system, tc, y, hs, g0, gs, j) for j in earlier]
            k = int(earlier[int(np.argmin(ths))])
            hs *= min(ths)
            ys, st = _rk4_stages(system, tc, y, hs)
            ts = tc + hs
        if m is not None:
            aug = np.hstack([m, np.zeros((n, 1))])
            td = np.append(tau, 0.0) if moved else None
            mf, d_tr = _rk4_tangent(system, st, hs, aug, td, np.append(np.zeros(n), 1.0),
                                    (moved, ys))
            tr += d_tr
            m_fixed, b = mf[:, :n], mf[:, n]
            gy, gt = system.surface_gradient(ts, ys, k, n_sw)
            dhs = -(gt * tau + gy @ m_fixed) / (gt + gy @ b)
            m = m_fixed + np.outer(b, dhs)
            tau = tau + dhs
            moved = True
        if k >= n_sw:  # an impact: the state jumps
            y_plus, ry, rt = system.jump(ts, ys, k - n_sw)
            if m is not None:
                f_minus, f_plus = system.rhs(ts, ys), system.rhs(ts, y_plus)
                gy, gt = system.surface_gradient(ts, ys, k, n_sw)
                salt = ry + np.outer(f_plus - ry @ f_minus - rt, gy) / (gy @ f_minus + gt)
                tr += float(np.log(abs(np.linalg.det(salt))))
                m = ry @ m + np.outer(rt, tau)
            ys = y_plus
        if counts is not None:
            counts[k] += 1
        if k >= n_sw:
            side = -1.0  # after the reset, on the allowed side
        elif entered is not None and entered[0] == k:
            side = -entered[1]  # crossed back
        else:
            side = -1.0 if g0[k] > 0 else 1.0
        y, tc, entered = ys, ts, (k, side)
        splits += 1
    raise AssertionError("unreachable")  # pragma: no cover


def rk4_map_with_tangent(system: ODESystem, y, t0: float, period: float, steps: int,
                         n: int = 1, counts=None):  # fmt: skip
    """``(y(t0 + n T), M, int tr J dt)``: ``n * steps`` RK4 steps and the exact derivative of
    that discrete map, ``M = d y_end / d y0`` (from the system's Jacobian at every stage; with
    no analytic Jacobian, central differences make ``M`` approximate). Steps are cut where one
    of the system's ``switches`` changes sign or an impact surface is reached (the state
    reset there); ``M`` includes the crossing times' dependence on ``y0`` and the resets'
    derivatives. ``counts`` (optional, one per surface, kinks first) counts the crossings."""
    y = np.array(y, dtype=float)
    if system.nonsmooth and system.time_scale == 1.0:
        system = replace(system, time_scale=float(period))
    m = np.eye(y.size)
    h = period / steps
    tr = 0.0
    for i in range(n * steps):
        y, m, d_tr, _ = _step_split(system, t0 + i * h, y, m, h, counts)
        tr += d_tr
    return y, m, tr


def rk4_map_events(system: ODESystem, y, t0: float, period: float, steps: int, n: int = 1):
    """The number of crossings of each surface (kinks, then impact surfaces) over ``n``
    periods of the RK4 map from ``y``: the orbit's event signature."""
    y = np.array(y, dtype=float)
    counts = np.zeros(system.surfaces(t0, y).size, dtype=int)
    h = period / steps
    for i in range(n * steps):
        y = _step_split(system, t0 + i * h, y, None, h, counts)[0]
    return tuple(int(c) for c in counts)
