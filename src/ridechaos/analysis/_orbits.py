"""Periodic orbits of periodically forced systems: shooting on the stroboscopic map, Floquet
multipliers, and pseudo-arclength continuation with bifurcation detection.

The period is fixed by the forcing (``n T``), so there is no phase condition and no trivial
multiplier: Newton solves ``P^n(y) - y = 0`` where ``P`` is the RK4 map over one forcing period.
Its Jacobian ``M`` is the derivative of that *discrete* map, carried through the same RK4 stages
(the variational equations of the scheme, not of the flow), so Newton converges quadratically
and the multipliers are those of the map that is integrated.

Everything here works on an *evaluator*, ``evaluate(y, p) -> (P^n(y), M, trace_integral)``,
so the generic ODE layer (:func:`periodic_orbit`, :func:`continue_orbit`) and the half car's
batched kernel share the Newton, continuation and detection code.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ridechaos.analysis._normal_form import normal_form
from ridechaos.analysis._systems import ODESystem

KINDS = ("fold", "period-doubling", "torus", "grazing")


# -- the RK4 map and its derivative for a generic ODE ------------------------------------------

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
    lo, hi, f_lo, f_hi, side = 0.0, 1.0, g0[k], g1[k], 0
    th = 0.5
    for _ in range(80):
        th = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < th < hi:
            th = 0.5 * (lo + hi)
        f = system.surfaces(t + th * h, _rk4_stages(system, t, y, th * h)[0])[k]
        if f == 0 or hi - lo < 1e-14:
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
    lo, hi, f_lo, f_hi, side = 0.0, 1.0, d0, d1, 0
    th = 0.5
    for _ in range(80):
        th = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < th < hi:
            th = 0.5 * (lo + hi)
        f = _surface_rate(system, t + th * h, _rk4_stages(system, t, y, th * h)[0], k, n_sw)
        if f == 0 or hi - lo < 1e-14:
            break
        if f > 0:
            lo, f_lo = th, f
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = th, f
            if side == 1:
                f_lo *= 0.5
            side = 1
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


# -- results ------------------------------------------------------------------------------------

@dataclass
class Orbit:
    """A periodic orbit of the stroboscopic map, as Newton left it.

    ``point`` is the state at the section (``t = 0 mod n T``); ``multipliers`` the eigenvalues of
    the monodromy matrix of the RK4 map, largest modulus first; ``floquet_exponents``
    ``ln|mu| / (n T)`` (1/s); ``liouville_residual`` ``|ln|det M| - int tr J dt|`` (zero for the
    flow, O(h^4) for RK4: a check that ``M`` belongs to the trajectory).
    """

    point: np.ndarray
    multipliers: np.ndarray
    converged: bool
    residual: float
    iterations: int
    period: float
    n: int
    liouville_residual: float
    parameter: float | None = None

    @property
    def max_modulus(self) -> float:
        return float(np.max(np.abs(self.multipliers)))

    @property
    def stable(self) -> bool:
        return bool(self.converged and self.max_modulus < 1.0)

    @property
    def floquet_exponents(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return np.log(np.abs(self.multipliers)) / (self.n * self.period)

    def to_dict(self) -> dict:
        return {
            "point": [float(x) for x in self.point],
            "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
            "max_modulus": self.max_modulus, "stable": self.stable,
            "floquet_exponents": [float(x) for x in self.floquet_exponents],
            "converged": self.converged, "newton_iterations": self.iterations,
            "residual": self.residual, "period_s": self.period, "n": self.n,
            "liouville_residual": self.liouville_residual,
            **({} if self.parameter is None else {"parameter": self.parameter}),
        }  # fmt: skip


def sorted_multipliers(m: np.ndarray) -> np.ndarray:
    mu = np.linalg.eigvals(m)
    return mu[np.lexsort((-mu.imag, -np.abs(mu)))]


def newton(evaluate: Callable, y0, p, *, tol: float = 1e-11, max_iter: int = 30):
    """Solve ``P(y; p) = y`` by Newton with the map's exact Jacobian.

    ``evaluate(y, p) -> (P(y), M, trace_integral)``. Converged when the update and the residual
    are below ``tol`` relative to ``1 + |y|`` (max norm). Returns
    ``(y, M, trace_integral, converged, residual, iterations)``.
    """
    y = np.array(y0, dtype=float)
    d = y.size
    for it in range(1, max_iter + 1):
        py, m, tr = evaluate(y, p)
        r = py - y
        if not np.all(np.isfinite(r)):
            return y, m, tr, False, np.inf, it
        try:
            dy = np.linalg.solve(m - np.eye(d), -r)
        except np.linalg.LinAlgError:
            return y, m, tr, False, float(np.max(np.abs(r))), it
        y = y + dy
        scale = 1.0 + np.max(np.abs(y))
        if np.max(np.abs(dy)) < tol * scale:
            py, m, tr = evaluate(y, p)
            res = float(np.max(np.abs(py - y)))
            return y, m, tr, res < 1e3 * tol * scale, res, it
    py, m, tr = evaluate(y, p)
    return y, m, tr, False, float(np.max(np.abs(py - y))), max_iter


def _orbit_from(evaluate, y0, p, period, n, tol, max_iter, parameter=None) -> Orbit:
    y, m, tr, ok, res, it = newton(evaluate, y0, p, tol=tol, max_iter=max_iter)
    with np.errstate(divide="ignore"):
        liou = float(abs(np.log(abs(np.linalg.det(m))) - tr))
    return Orbit(point=y, multipliers=sorted_multipliers(m), converged=bool(ok), residual=res,
                 iterations=it, period=float(period), n=int(n), liouville_residual=liou,
                 parameter=parameter)  # fmt: skip


def _ode_evaluator(system_of: Callable, period_of: Callable, steps: int, n: int):
    def evaluate(y, p):
        return rk4_map_with_tangent(system_of(p), y, 0.0, period_of(p), steps, n)

    return evaluate


def periodic_orbit(system: ODESystem, y0, *, period: float, n: int = 1, steps: int = 256,
                   tol: float = 1e-11, max_iter: int = 30) -> Orbit:  # fmt: skip
    """The period-``n`` orbit of a system forced with period ``period`` (its section at
    ``t = 0``), by Newton from ``y0`` on the RK4 stroboscopic map with ``steps`` steps per period.

    Returns an :class:`Orbit`: section point, multipliers (complex, largest modulus first),
    whether Newton converged and its residual, Floquet exponents, stability.
    """
    _check_shooting(period, n, steps)
    ev = _ode_evaluator(lambda p: system, lambda p: period, steps, n)
    return _orbit_from(ev, y0, None, period, n, tol, max_iter)


def _check_shooting(period, n, steps):
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"period must be a finite number > 0, got {period!r}")
    if not (isinstance(n, int | np.integer) and n >= 1):
        raise ValueError(f"n must be a whole number >= 1, got {n!r}")
    if not (isinstance(steps, int | np.integer) and steps >= 4):
        raise ValueError(f"steps must be a whole number >= 4, got {steps!r}")


# -- test functions -------------------------------------------------------------------------------

def bifurcation_test_functions(mu: np.ndarray) -> dict:
    """Real test functions of the multipliers whose sign changes mark the codimension-1
    bifurcations of a map: ``fold`` ``prod(1 - mu)`` (a multiplier through +1),
    ``period-doubling`` ``prod(1 + mu)`` (through -1), ``torus`` ``prod(|mu_c| - 1)`` over the
    complex pairs (a pair through the unit circle), NaN without a complex pair, so that a
    neutral saddle (a real pair with product 1) is not taken for a torus. ``n_pairs`` is the
    number of complex pairs: a torus is only reported between points that have as many (a
    pair that turns real inside the circle is no crossing)."""
    mu = np.asarray(mu)
    fold = float(np.real(np.prod(1.0 - mu)))
    pd = float(np.real(np.prod(1.0 + mu)))
    upper = mu[mu.imag > 1e-9 * np.maximum(1.0, np.abs(mu))]
    torus = float(np.prod(np.abs(upper) - 1.0)) if upper.size else np.nan
    return {"fold": fold, "period-doubling": pd, "torus": torus, "n_pairs": int(upper.size)}


# -- continuation ---------------------------------------------------------------------------------

@dataclass
class Branch:
    """A branch of period-``n`` orbits against a parameter.

    ``parameter`` (K,), ``points`` (K, d), ``multipliers`` (K, d) complex, ``stable`` (K,),
    ``bifurcations``: dicts with ``kind`` (``fold``, ``period-doubling``, ``torus``,
    ``grazing``), ``parameter``, ``multipliers`` and ``point``; a period doubling or torus also
    carries its normal-form ``coefficient`` and ``criticality`` (``supercritical`` or
    ``subcritical``, see :func:`~ridechaos.analysis._normal_form.normal_form`); ``events``:
    per point, the event signature (crossings of each switching or impact surface over the
    period, for the half car its lift-offs, switches and stop engagements) when the system has
    one: a change of it along the branch is a grazing.
    """

    parameter: np.ndarray
    points: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    residual: np.ndarray
    bifurcations: list = field(default_factory=list)
    events: list = field(default_factory=list)
    name: str = "p"
    reached: bool = True

    def max_modulus(self) -> np.ndarray:
        return np.max(np.abs(self.multipliers), axis=1)


def _tangent(m, fp, prev=None):
    """Unit null vector of ``[M - I | F_p]`` (d x (d+1)), oriented along ``prev``."""
    d = m.shape[0]
    a = np.hstack([m - np.eye(d), fp[:, None]])
    _, _, vt = np.linalg.svd(a)
    t = vt[-1]
    if prev is not None and np.dot(t, prev) < 0:
        t = -t
    return t


def _fp(evaluate, y, p, dp):
    """dF/dp by central differences in the parameter (F = P(y; p) - y)."""
    a, _, _ = evaluate(y, p + dp)
    b, _, _ = evaluate(y, p - dp)
    return (a - b) / (2 * dp)


def _correct(evaluate, x_pred, t, x_prev, ds, tol, max_iter, pscale):
    """Newton on ``F(y, p) = 0`` with the arclength condition ``t . (x - x_prev) = ds``.

    ``dF/dy`` is the map's exact Jacobian at every iteration; ``dF/dp`` (central differences,
    two more evaluations) is taken once, at the predicted point: the corrector stays quadratic
    in ``y`` and the parameter column costs no more than it must."""
    x = x_pred.copy()
    d = x.size - 1
    fp = None
    for it in range(1, max_iter + 1):
        y, p = x[:d], x[d]
        py, m, tr = evaluate(y, p)
        r = py - y
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(m))):
            return None
        if it > 4 and max(np.max(np.abs(r)), abs(np.dot(t, x - x_prev) - ds)) < 0.1 * tol * (
                1.0 + np.max(np.abs(x))):  # fmt: skip
            # on the branch to tolerance while the steps stall at rounding (a Jacobian near a
            # grazing, where the crossing times' sensitivity grows without bound)
            return x, m, tr, it, float(np.max(np.abs(r)))
        if fp is None:
            fp = _fp(evaluate, y, p, 1e-6 * pscale)
        jac = np.vstack([np.hstack([m - np.eye(d), fp[:, None]]), t[None, :]])
        rhs = -np.concatenate([r, [np.dot(t, x - x_prev) - ds]])
        try:
            dx = np.linalg.solve(jac, rhs)
        except np.linalg.LinAlgError:
            return None
        x = x + dx
        if np.max(np.abs(dx)) < tol * (1.0 + np.max(np.abs(x))):
            py, m, tr = evaluate(x[:d], x[d])
            if not np.all(np.isfinite(py)):
                return None
            return x, m, tr, it, float(np.max(np.abs(py - x[:d])))
    return None


def _continue(evaluate, y0, p0, p1, *, ds0, ds_max, tol, max_iter, max_points, events_of,
              name, locate_tol, start_tangent=None, impact_grazing=None):  # fmt: skip
    """Pseudo-arclength continuation from ``(y0, p0)`` towards ``p1``.

    The arclength is measured in scaled variables: the state over its largest component on
    the first orbit, the parameter over ``|p1 - p0|``; so ``ds`` is a fraction of the way and
    an orbit whose velocities are large does not shrink the parameter steps. ``ds0`` and
    ``ds_max`` are in those units (fractions of the parameter span when the orbit is still).

    With ``start_tangent`` (a direction in the state, at fixed parameter) ``y0`` is taken as an
    orbit as it is (a branch point, where Newton's matrix is singular) and the first step goes
    along that direction: branch switching."""
    if start_tangent is None:
        y, m, tr, ok, res, _ = newton(evaluate, y0, p0, tol=tol, max_iter=max_iter)
        if not ok:
            raise ValueError(f"no periodic orbit found at {name} = {p0:g} (Newton residual "
                             f"{res:.2g})")  # fmt: skip
    else:
        y = np.array(y0, dtype=float)
        py, m, tr = evaluate(y, p0)
        res = float(np.max(np.abs(py - y)))
    d = y.size
    big = np.max(np.abs(y))
    wy = np.full(d, big if big > 0 else 1.0)
    wp = abs(p1 - p0)

    def ev(ys, ps):
        py, mm, trr = evaluate(ys * wy, ps * wp)
        return py / wy, mm * wy[None, :] / wy[:, None], trr

    ys, q0, q1 = y / wy, p0 / wp, p1 / wp
    pscale = max(abs(q0), abs(q1), 1e-12)
    direction = np.sign(q1 - q0) or 1.0
    m = m * wy[None, :] / wy[:, None]
    fp = _fp(ev, ys, q0, 1e-6 * pscale)
    if start_tangent is None:
        t = _tangent(m, fp)
        if np.sign(t[-1]) != direction:
            t = -t
    else:
        t = np.concatenate([np.asarray(start_tangent, dtype=float) / wy, [0.0]])
        t /= np.linalg.norm(t)
    xs, ms, res_list = [np.concatenate([ys, [q0]])], [m], [res]
    evs = [events_of(y, p0)] if events_of else []
    ds = ds0
    reached = False
    while len(xs) < max_points:
        x_prev = xs[-1]
        pred = x_prev + ds * t
        got = _correct(ev, pred, t, x_prev, ds, tol, max_iter, pscale)
        if got is None:
            ds *= 0.5
            if abs(ds) < 1e-10 * ds_max:
                break
            continue
        x, m, tr, it, res = got
        xs.append(x)
        ms.append(m)
        res_list.append(res)
        if events_of:
            evs.append(events_of(x[:d] * wy, x[d] * wp))
        fp = _fp(ev, x[:d], x[d], 1e-6 * pscale)
        t = _tangent(m, fp, t)
        if it <= 4:
            ds = min(ds * 1.5, ds_max)
        elif it > 8:
            ds *= 0.6
        if (x[d] - q1) * direction >= 0:
            reached = True
            # end exactly at the stop value: Newton at fixed p from the chord's interpolation
            xa = xs[-2]
            w = (q1 - xa[d]) / (x[d] - xa[d]) if x[d] != xa[d] else 1.0
            ye, me, _, ok_e, res_e, _ = newton(ev, xa[:d] + w * (x[:d] - xa[:d]), q1, tol=tol,
                                               max_iter=max_iter)  # fmt: skip
            if ok_e:
                xs[-1], ms[-1], res_list[-1] = np.concatenate([ye, [q1]]), me, res_e
                if events_of:
                    evs[-1] = events_of(ye * wy, q1 * wp)
            break
    xs = np.array(xs)
    mus = np.array([sorted_multipliers(mm) for mm in ms])
    br = Branch(parameter=xs[:, d] * wp, points=xs[:, :d] * wy, multipliers=mus,
                stable=np.max(np.abs(mus), axis=1) < 1.0, residual=np.array(res_list),
                events=evs, name=name, reached=reached)  # fmt: skip
    events_scaled = (lambda x: events_of(x[:d] * wy, x[d] * wp)) if events_of else None

    def criticality(ys_, ps_, kind):
        try:
            return normal_form(evaluate, ys_ * wy, ps_ * wp, kind)
        except (ValueError, np.linalg.LinAlgError):
            return {"coefficient": float("nan"), "criticality": "unknown"}

    found = _detect(ev, br, xs, tol, max_iter, pscale, locate_tol, events_scaled, criticality)
    for b in found:  # back to the caller's units
        b["parameter"] *= wp
        b["point"] = [float(v) for v in np.asarray(b["point"]) * wy]
    if impact_grazing is not None:
        _impact_grazings(br, found, impact_grazing, evaluate, locate_tol * wp * pscale)
    br.bifurcations = found
    return br


def _impact_grazings(br, found, locate, evaluate, ptol):
    """Grazings of impact surfaces, located from the side where the orbit does not impact.

    There the orbit is an orbit of the field without the impact, and the grazing is where the
    largest value of the surface's function along it reaches zero: a smooth function of the
    parameter, found by regula falsi to ``ptol``. (On the impacting side the multipliers grow
    without bound as the impact velocity goes to zero, so neither bisection on the branch nor
    the continuation itself gets close: the continuation stalls just short of the grazing.)
    Replaces the located point of a grazing found between two branch points, and adds the one
    at the branch's end when the continuation stalls there."""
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


def _locate(evaluate, kind, xa, xb, fa, fb, tol, max_iter, pscale, locate_tol):
    """The zero of a test function between branch points ``xa`` and ``xb`` (where it changes
    sign): regula falsi (Illinois) on the chord ``xa + s (xb - xa)``, each trial point put back
    on the branch by Newton within the hyperplane through it normal to the chord (so folds,
    where the parameter turns, are found as well as crossings)."""
    d = xa.size - 1
    chord = xb - xa
    t = chord / np.linalg.norm(chord)
    lo, hi, f_lo, f_hi = 0.0, 1.0, fa, fb
    best, side, p_prev = None, 0, np.inf
    for _ in range(100):
        s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        x0 = xa + s * chord
        got = _correct(evaluate, x0, t, x0, 0.0, tol, max_iter, pscale)
        if got is None:
            return best
        x, m, _, _, _ = got
        mu = sorted_multipliers(m)
        f = bifurcation_test_functions(mu)[kind]
        best = (x[d], x[:d], mu)
        if f == 0 or not np.isfinite(f):
            break
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = s, f
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = s, f
            if side == 1:
                f_lo *= 0.5
            side = 1
        if abs(x[d] - p_prev) <= locate_tol * pscale or (hi - lo) < 1e-14:
            break
        p_prev = x[d]
    return best


def _locate_grazing(evaluate, events_of, xa, xb, ev_a, tol, max_iter, pscale, locate_tol):
    """Where the event signature changes between branch points ``xa`` (signature ``ev_a``)
    and ``xb``: bisection on the chord, each trial put back on the branch as in
    :func:`_locate`. Returns ``(parameter, point before, point after, events before, events
    after)`` of the last bracket, or None when a trial leaves the branch."""
    d = xa.size - 1
    chord = xb - xa
    t = chord / np.linalg.norm(chord)
    lo_x, hi_x, ev_lo, ev_hi = xa, xb, ev_a, events_of(xb)
    lo, hi = 0.0, 1.0
    for _ in range(60):
        if abs(hi_x[d] - lo_x[d]) <= locate_tol * pscale:
            break
        s = 0.5 * (lo + hi)
        x0 = xa + s * chord
        got = _correct(evaluate, x0, t, x0, 0.0, tol, max_iter, pscale)
        if got is None:
            # at a grazing the split map is continuous only to about 1e-10 (a crossing pair
            # that the step's checks see or miss), so Newton can stall above ``tol``: the
            # trial's signature needs the branch to 1e-8, not to ``tol``
            got = _correct(evaluate, x0, t, x0, 0.0, max(tol, 1e-8), max_iter, pscale)
        if got is None:
            return None
        x = got[0]
        ev = events_of(x)
        if ev == ev_a:
            lo, lo_x, ev_lo = s, x, ev
        else:
            hi, hi_x, ev_hi = s, x, ev
    return 0.5 * (lo_x[d] + hi_x[d]), lo_x[:d], hi_x[:d], ev_lo, ev_hi


def _detect(evaluate, br: Branch, xs, tol, max_iter, pscale, locate_tol, events_of=None,
            criticality=None):  # fmt: skip
    out = []
    tf = [bifurcation_test_functions(mu) for mu in br.multipliers]
    for i in range(len(xs) - 1):
        for kind in ("fold", "period-doubling", "torus"):
            a, b = tf[i][kind], tf[i + 1][kind]
            if not (np.isfinite(a) and np.isfinite(b)) or np.sign(a) == np.sign(b):
                continue
            if kind == "torus" and (min(abs(a), abs(b)) < 1e-9
                                    or tf[i]["n_pairs"] != tf[i + 1]["n_pairs"]):
                continue  # a pair held on the circle (conservative), or a pair turned real
            got = _locate(evaluate, kind, xs[i], xs[i + 1], a, b, tol, max_iter, pscale, locate_tol)
            if got is None:
                continue
            p, y, mu = got
            found = {"kind": kind, "parameter": float(p), "point": [float(v) for v in y],
                     "multipliers": [[float(z.real), float(z.imag)] for z in mu],
                     "between_points": [i, i + 1]}  # fmt: skip
            if criticality is not None and kind != "fold":
                nf = criticality(y, p, kind)
                found["coefficient"], found["criticality"] = nf["coefficient"], nf["criticality"]
            out.append(found)
        if br.events and br.events[i] != br.events[i + 1]:
            # located by bisection where the evaluator gives events; else the interval's middle
            got = (_locate_grazing(evaluate, events_of, xs[i], xs[i + 1], br.events[i], tol,
                                   max_iter, pscale, locate_tol) if events_of else None)  # fmt: skip
            p, y, before, after = (float(0.5 * (xs[i, -1] + xs[i + 1, -1])), xs[i + 1, :-1],
                                   br.events[i], br.events[i + 1])  # fmt: skip
            if got is not None:
                p, _, y, before, after = got
            mu = br.multipliers[i + 1] if got is None else sorted_multipliers(
                evaluate(y, p)[1])  # fmt: skip
            out.append({"kind": "grazing", "parameter": float(p), "point": [float(v) for v in y],
                        "multipliers": [[float(z.real), float(z.imag)] for z in mu],
                        "between_points": [i, i + 1], "located": got is not None,
                        "events_before": before, "events_after": after})  # fmt: skip
    return sorted(out, key=lambda b: (b["between_points"][0], b["parameter"]))


def continue_orbit(family: Callable, y0, *, parameter: str = "p", start: float, stop: float,
                   period, n: int = 1, steps: int = 256, ds: float = 0.01,
                   ds_max: float = 0.05, tol: float = 1e-11, max_iter: int = 12,
                   max_points: int = 2000, locate_tol: float = 1e-9) -> Branch:  # fmt: skip
    """Continue the period-``n`` orbit of ``family(p)`` (a forced ODE system for parameter
    ``p``) from ``p = start`` to ``stop`` by pseudo-arclength continuation, and locate the
    folds, period doublings and tori on the way.

    ``period`` is the forcing period, a number or a function of ``p``. ``y0`` is a guess of the
    orbit's section point at ``start``. ``ds`` and ``ds_max`` are the first and the largest
    arclength step, in scaled units (a fraction of ``|stop - start|`` when the orbit does not
    move). Returns a :class:`Branch`.
    """
    period_of = period if callable(period) else (lambda p, _T=float(period): _T)
    _check_shooting(period_of(start), n, steps)
    span = abs(stop - start)
    if not span > 0:
        raise ValueError("start and stop must differ")
    ds_max = ds_max or 0.05
    ds = ds or 0.01
    ev = _ode_evaluator(family, period_of, steps, n)
    return _continue(ev, y0, float(start), float(stop), ds0=ds, ds_max=ds_max, tol=tol,
                     max_iter=max_iter, max_points=max_points,
                     events_of=_ode_events(family, period_of, steps, n, start), name=parameter,
                     locate_tol=locate_tol,
                     impact_grazing=(_ode_impact_grazing(family, period_of, steps, n)
                                     if family(start).impacts is not None else None))  # fmt: skip


def _ode_events(family, period_of, steps, n, p0):
    """The event signature of a generic family's orbits (crossings of each switching and impact
    surface over the period), or None for a smooth family."""
    if not family(p0).nonsmooth:
        return None

    def events_of(y, p):
        return rk4_map_events(family(p), y, 0.0, period_of(p), steps, n)

    return events_of
