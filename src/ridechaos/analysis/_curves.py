"""Two-parameter continuation of a located fold, period doubling or torus: the bifurcation
followed as a curve in two parameters on the extended system (orbit and test function)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ridechaos.analysis._orbits import (
    _check_shooting,
    bifurcation_test_functions,
    rk4_map_with_tangent,
    sorted_multipliers,
)


@dataclass
class BifurcationCurve:
    """A bifurcation of kind ``kind`` followed in two parameters: ``p`` (K,), ``q`` (K,) the
    curve, ``points`` (K, d) the orbit's section point along it, ``multipliers`` (K, d),
    ``residual`` (K,) of the extended system, ``reached``: whether ``q`` got to its stop."""

    kind: str
    p: np.ndarray
    q: np.ndarray
    points: np.ndarray
    multipliers: np.ndarray
    residual: np.ndarray
    names: tuple = ("p", "q")
    reached: bool = True


def continue_bifurcation(family: Callable, bifurcation: dict, *, start: float, stop: float,
                         period, n: int = 1, steps: int = 256, names=("p", "q"),
                         ds: float = 0.02, ds_max: float = 0.1, tol: float = 1e-10,
                         max_iter: int = 15, max_points: int = 400) -> BifurcationCurve:  # fmt: skip
    """Follow a located fold, period doubling or torus of ``family(p, q)`` in two parameters.

    ``bifurcation`` is an entry of a :class:`Branch` continued in ``p`` at ``q = start`` (its
    ``parameter`` is ``p*``). The curve solves the extended system ``P^n(y; p, q) = y``,
    ``g(M) = 0`` with ``g`` the kind's test function of the multipliers
    (:func:`bifurcation_test_functions`), ``d + 1`` equations in ``(y, p, q)``, by
    pseudo-arclength from ``q = start`` towards ``stop``; the extended system's Jacobian is
    taken by central differences (it needs the test function's derivatives). ``period`` is a
    number or a function ``period(p, q)``. Returns a :class:`BifurcationCurve`.
    """
    period_of = period if callable(period) else (lambda p, q, _T=float(period): _T)
    _check_shooting(period_of(float(bifurcation["parameter"]), start), n, steps)

    def evaluate(y, p, q):
        return rk4_map_with_tangent(family(p, q), y, 0.0, period_of(p, q), steps, n)[:2]

    return follow_bifurcation(evaluate, bifurcation, start=start, stop=stop, names=names, ds=ds,
                              ds_max=ds_max, tol=tol, max_iter=max_iter, max_points=max_points)


def _curve_test(mu, kind):
    """The test function a bifurcation curve keeps at zero: the detection's for a fold or a
    period doubling; for a torus, ``|mu| - 1`` of the complex pair nearest the unit circle
    (the product over all pairs that detection uses changes sign again where a second pair
    crosses, and would lead the curve there)."""
    if kind != "torus":
        return bifurcation_test_functions(mu)[kind]
    upper = mu[mu.imag > 1e-9 * np.maximum(1.0, np.abs(mu))]
    if upper.size == 0:
        return np.nan
    r = np.abs(upper) - 1.0
    return float(r[np.argmin(np.abs(r))])


def follow_bifurcation(evaluate: Callable, bifurcation: dict, *, start: float, stop: float,
                       names=("p", "q"), ds: float = 0.02, ds_max: float = 0.1,
                       tol: float = 1e-10, max_iter: int = 15, max_points: int = 400,
                       p_scale: float | None = None) -> BifurcationCurve:  # fmt: skip
    """:func:`continue_bifurcation` for any map: ``evaluate(y, p, q) -> (P(y), M)``.

    The arclength is measured with ``q`` over its span and ``p`` over ``p_scale`` (default the
    same span: right when both parameters have like units; pass ``p``'s own size otherwise, as
    the half car does for a hump height against a speed)."""
    kind = bifurcation.get("kind")
    if kind not in ("fold", "period-doubling", "torus"):
        raise ValueError(f"kind must be fold, period-doubling or torus, got {kind!r}")
    p0 = float(bifurcation["parameter"])
    if not abs(stop - start) > 0:
        raise ValueError("start and stop must differ")
    y0 = np.asarray(bifurcation["point"], dtype=float)
    d = y0.size
    big = float(np.max(np.abs(y0)))
    w = np.concatenate([np.full(d, big if big > 0 else 1.0),
                        [abs(p_scale) if p_scale else abs(stop - start), abs(stop - start)]])

    def g_of(z):
        """``(G(z), multipliers, dG_state/dz_state)``: the state block of the extended
        system's Jacobian is the map's own tangent, ``M - I`` (exact, free with every
        evaluation; the state's scale is one number, so scaling leaves ``M`` as it is)."""
        x = z * w
        bad = np.full(d + 1, np.nan), np.full(d, np.nan), None
        if not np.all(np.isfinite(x)):
            return bad
        try:
            py, m = evaluate(x[:d], x[d], x[d + 1])
        except ValueError:  # a parameter out of its range (a hump height < 0, ...)
            return bad
        if not np.all(np.isfinite(m)):
            return bad
        mu = sorted_multipliers(m)
        return (np.concatenate([(py - x[:d]) / w[:d], [_curve_test(mu, kind)]]), mu,
                np.asarray(m) - np.eye(d))  # fmt: skip

    def jac(z):
        cols = []
        for i in range(d + 2):
            h = 1e-6 * (1.0 + abs(z[i]))
            e = np.zeros(d + 2)
            e[i] = h
            cols.append((g_of(z + e)[0] - g_of(z - e)[0]) / (2 * h))
        return np.array(cols).T

    def newton_on(z, extra_row, extra_rhs, j0=None):
        """Newton on G(z) = 0 plus one linear condition ``extra_row . z = extra_rhs``. The
        parameter columns and the test function's row of the Jacobian (central differences,
        ``2 (d + 2)`` evaluations) are taken once, at the start or from ``j0`` (the previous
        point's, which the tangent needed anyway), and kept; the state block is the exact
        ``M - I`` of each iterate; the last step is a full Newton step. Returns ``(z,
        multipliers, residual, the Jacobian of that step)`` (the tangent at ``z`` reuses it)."""
        fresh = j0 is None
        jz = jac(z) if fresh else j0.copy()
        last = np.inf
        for _ in range(max_iter):
            f, mu, mi = g_of(z)
            if not np.all(np.isfinite(f)):
                return None
            size = float(np.max(np.abs(f)))
            if not fresh and size > 0.25 * last:  # the kept rows no longer contract: renew
                jz, fresh = jac(z), True
            last = size
            if not np.all(np.isfinite(jz)):
                return None
            jz[:d, :d] = mi
            a = np.vstack([jz, extra_row])
            rhs = -np.concatenate([f, [extra_row @ z - extra_rhs]])
            try:
                dz = np.linalg.solve(a, rhs)
            except np.linalg.LinAlgError:
                return None
            z = z + dz
            if np.max(np.abs(dz)) < tol * (1.0 + np.max(np.abs(z))):
                if not fresh:  # kept rows converge linearly: one full Newton step to end
                    jz, fresh = jac(z), True
                    continue
                f, mu, _ = g_of(z)
                return z, mu, float(np.max(np.abs(f))), jz
        return None

    # polish the located point at q = start (q held by the extra row)
    z0 = np.concatenate([y0, [p0, start]]) / w
    row_q = np.zeros(d + 2)
    row_q[d + 1] = 1.0
    got = newton_on(z0, row_q, start / w[d + 1])
    if got is None:
        raise ValueError(f"the {kind} at {names[0]} = {p0:g} could not be put on the extended "
                         "system")  # fmt: skip
    z, mu, res, jz = got
    direction = np.sign(stop - start)

    def tangent(z, prev=None, jz=None):
        """The curve's unit tangent at ``z`` (from ``jz``, the Jacobian there, when given) and
        that Jacobian; None where the Jacobian is not finite."""
        jz = jac(z) if jz is None else jz
        if not np.all(np.isfinite(jz)):  # a neighbour left the physical range
            return None, None
        _, _, vt = np.linalg.svd(jz)
        t = vt[-1]
        if prev is not None:
            return (t if t @ prev >= 0 else -t), jz
        return (t if np.sign(t[d + 1]) == direction else -t), jz

    t, jz = tangent(z, None, jz)
    if t is None:
        raise ValueError(f"the extended system has no derivative at the {kind}")
    zs, mus, res_list = [z], [mu], [res]
    reached = False
    step = ds
    while len(zs) < max_points:
        pred = zs[-1] + step * t
        got = newton_on(pred, t, t @ pred, jz)
        if got is None:
            step *= 0.5
            if step < 1e-8 * ds_max:
                break
            continue
        z, mu, res, jz = got
        zs.append(z)
        mus.append(mu)
        res_list.append(res)
        t, jz = tangent(z, t, jz)
        if t is None:
            break
        step = min(step * 1.5, ds_max)
        if (z[d + 1] * w[d + 1] - stop) * direction >= 0:
            reached = True
            # end exactly at q = stop: Newton with q held, from the chord's interpolation
            za = zs[-2]
            f = (stop / w[d + 1] - za[d + 1]) / (z[d + 1] - za[d + 1])
            end = newton_on(za + f * (z - za), row_q, stop / w[d + 1], jz)
            if end is not None:
                zs[-1], mus[-1], res_list[-1] = end[:3]
            break
    xs = np.array(zs) * w
    return BifurcationCurve(kind=kind, p=xs[:, d], q=xs[:, d + 1], points=xs[:, :d],
                            multipliers=np.array(mus), residual=np.array(res_list),
                            names=tuple(names), reached=reached)  # fmt: skip
