"""Branch switching at a period doubling: from a located doubling of a period-``n`` branch
onto the period-``2n`` branch that leaves there (generic systems and, through evaluators, the
half car)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ridechaos.analysis._orbits import Branch, _check_shooting, _continue, _ode_evaluator


def switch_branch(family: Callable, bifurcation: dict, *, stop: float, period, n: int = 1,
                  steps: int = 256, parameter: str = "p", ds: float = 0.01, ds_max: float = 0.05,
                  tol: float = 1e-11, max_iter: int = 12, max_points: int = 2000,
                  locate_tol: float = 1e-9) -> Branch:  # fmt: skip
    """Switch at a period doubling of a period-``n`` branch onto the period-``2n`` branch.

    ``bifurcation`` is a ``"period-doubling"`` entry of a :class:`Branch` of
    :func:`continue_orbit` for the same ``family``, ``period``, ``n`` and ``steps``. At the
    doubling the ``2n`` map has a pitchfork: the new branch leaves the old one along the
    eigenvector of the multiplier ``-1`` at fixed parameter, and its two section points (one
    orbit, ``y* +- a e`` to first order) grow like ``sqrt(|p - p*|)``. The branch is continued
    from there towards ``stop`` by pseudo-arclength, with detection as in
    :func:`continue_orbit` (the pitchfork itself, where the ``2n`` map has a multiplier ``+1``,
    is not reported). Returns the period-``2n`` :class:`Branch`.
    """
    if bifurcation.get("kind") != "period-doubling":
        raise ValueError(f"branch switching is for a period doubling, got {bifurcation.get('kind')!r}")
    period_of = period if callable(period) else (lambda p, _T=float(period): _T)
    p0 = float(bifurcation["parameter"])
    y0 = np.asarray(bifurcation["point"], dtype=float)
    _check_shooting(period_of(p0), n, steps)
    if not abs(stop - p0) > 0:
        raise ValueError("stop must differ from the period doubling's parameter")
    return switch_with(_ode_evaluator(family, period_of, steps, n),
                       _ode_evaluator(family, period_of, steps, 2 * n), y0, p0, float(stop),
                       ds=ds, ds_max=ds_max, tol=tol, max_iter=max_iter,
                       max_points=max_points, parameter=parameter,
                       locate_tol=locate_tol)  # fmt: skip


def switch_with(evaluate_n: Callable, evaluate_2n: Callable, y0, p0: float, stop: float, *,
                ds: float, ds_max: float, tol: float, max_iter: int, max_points: int,
                parameter: str, locate_tol: float, events_of=None) -> Branch:  # fmt: skip
    """Branch switching on evaluators: the period-``n`` map's eigenvector of ``mu = -1`` at
    the doubling ``(y0, p0)`` is the first step of the period-``2n`` branch (see
    :func:`switch_branch`); shared by the generic layer and the half car."""
    _, m1, _ = evaluate_n(y0, p0)
    if not np.all(np.isfinite(m1)):
        raise ValueError(f"the map cannot be evaluated at {parameter} = {p0:g}")
    w, vecs = np.linalg.eig(m1)
    k = int(np.argmin(np.abs(w + 1.0)))
    if abs(w[k] + 1.0) > 1e-3:
        raise ValueError(f"no multiplier -1 at {parameter} = {p0:g} (nearest {w[k]:.4g})")
    e = np.real(vecs[:, k])
    e /= np.linalg.norm(e)
    with np.errstate(over="ignore", invalid="ignore"):  # a rejected predictor may blow up
        br = _continue(evaluate_2n, y0, p0, stop, ds0=ds, ds_max=ds_max, tol=tol,
                       max_iter=max_iter, max_points=max_points, events_of=events_of,
                       name=parameter, locate_tol=locate_tol, start_tangent=e)  # fmt: skip
    span = abs(stop - p0)
    br.bifurcations = [b for b in br.bifurcations
                       if not (b["kind"] == "fold" and abs(b["parameter"] - p0) < 1e-6 * span)]
    return br
