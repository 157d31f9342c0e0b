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
from dataclasses import dataclass, field

import numpy as np

from ridechaos.analysis._grazing import _impact_grazings, _ode_impact_grazing
from ridechaos.analysis._normal_form import normal_form
from ridechaos.analysis._splitmap import rk4_map_events, rk4_map_with_tangent
from ridechaos.analysis._systems import ODESystem

__all__ = ["KINDS", "Orbit", "Branch", "periodic_orbit", "continue_orbit", "newton",
           "bifurcation_test_functions", "sorted_multipliers", "rk4_map_with_tangent",
           "rk4_map_events"]  # fmt: skip

KINDS = ("fold", "period-doubling", "torus", "grazing")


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
