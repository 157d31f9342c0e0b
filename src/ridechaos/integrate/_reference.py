"""Accuracy reference: scipy's DOP853 at tight tolerance, piece by piece along the road.

The road rate jumps at each corner of the trapezoid; an adaptive method that steps over a jump
loses its order there. So the run is cut at every instant an axle reaches a corner and at
every requested output time, and DOP853 integrates each smooth piece on its own.
"""

from __future__ import annotations

import numpy as np

from ridechaos._numba import nb
from ridechaos.integrate._api import _pack_vehicles, constant_profile
from ridechaos.integrate._numerics import Numerics
from ridechaos.integrate._path import ppval
from ridechaos.model import ActiveForces, Vehicle
from ridechaos.model._equations import accelerations
from ridechaos.road import HumpField, next_corner, road_piece
from ridechaos.speed import SpeedProfile


@nb.njit(cache=True)
def _rhs(p, fast, act, y, zf, zfd, zr, zrd):
    a_b, a_th, a_f, a_r = accelerations(p, 0, fast, act, y[0], y[1], y[2], y[3], y[4],
                                        y[5], y[6], y[7], zf, zfd, zr, zrd)  # fmt: skip
    out = np.empty(8)
    out[0], out[1], out[2], out[3] = y[1], a_b, y[3], a_th
    out[4], out[5], out[6], out[7] = y[5], a_f, y[7], a_r
    return out


def _corner_positions(road: HumpField, s_lo: float, s_hi: float) -> list[float]:
    packed = road.pack()
    out, s = [], s_lo
    while True:
        c, _ = next_corner(s, packed, 0.0)
        if not c < s_hi:
            return out
        out.append(c)
        s = c


def reference_solve(profile: SpeedProfile, t_eval, vehicle: Vehicle = Vehicle(),
                    road: HumpField = HumpField(), y0=None, active: ActiveForces | None = None,
                    rtol: float = 1e-12, atol: float = 1e-13) -> np.ndarray:  # fmt: skip
    """States at the times ``t_eval`` (s), shape ``(len(t_eval), 8)``, by piecewise DOP853."""
    t_eval = np.asarray(t_eval, dtype=float)
    xb, cv, cs = profile.kernel_arrays()
    p, fast, act = _pack_vehicles(vehicle, 1, active)
    p = np.ascontiguousarray(p.T)
    packed = road.pack()
    wb = vehicle.wheelbase
    t_end = float(t_eval.max())
    s0 = road.start
    s_end = s0 + ppval(xb, cs, t_end)

    from scipy.integrate import solve_ivp  # SciPy loads only where the reference runs
    from scipy.optimize import brentq

    def time_at(s):
        if s <= s0:
            return 0.0
        return brentq(lambda t: s0 + ppval(xb, cs, t) - s, 0.0, t_end, xtol=1e-15, rtol=1e-15)

    cuts = [time_at(c) for c in _corner_positions(road, s0, s_end)]
    cuts += [time_at(c + wb) for c in _corner_positions(road, s0 - wb, s_end - wb)]
    knots = np.unique(np.concatenate([[0.0], cuts, t_eval]))
    knots = knots[knots <= t_end]
    y = np.zeros(8) if y0 is None else np.array(y0, dtype=float)
    states = {0.0: y.copy()}
    for ta, tb in zip(knots[:-1], knots[1:], strict=True):
        s_mid = s0 + ppval(xb, cs, 0.5 * (ta + tb))
        zf0, sf, sf0 = road_piece(s_mid, packed)
        zr0, sr, sr0 = road_piece(s_mid - wb, packed)

        def f(t, yy, zf0=zf0, sf=sf, sf0=sf0, zr0=zr0, sr=sr, sr0=sr0):
            s = s0 + ppval(xb, cs, t)
            v = ppval(xb, cv, t)
            return _rhs(p, fast, act, yy, zf0 + sf * (s - sf0), sf * v,
                        zr0 + sr * (s - wb - sr0), sr * v)  # fmt: skip

        sol = solve_ivp(f, (ta, tb), y, method="DOP853", rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"DOP853 failed on [{ta}, {tb}]: {sol.message}")
        y = sol.y[:, -1]
        states[tb] = y.copy()
    return np.array([states[t] for t in t_eval])


def reference_section(speed: float, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                      numerics: Numerics = Numerics(), y0=None,
                      active: ActiveForces | None = None, **tolerances) -> np.ndarray:  # fmt: skip
    """The stroboscopic section at constant ``speed`` (m/s) by DOP853, shape (periods, 8).

    Sampled at the same instants as :func:`ridechaos.strobe_sweep`.
    """
    period = road.period / speed
    n0 = numerics.first_period(period)
    t_eval = (n0 + np.arange(numerics.periods)) * period
    profile = constant_profile(speed, road, numerics)
    return reference_solve(profile, t_eval, vehicle, road, y0, active, **tolerances)


def jacobian(vehicle: Vehicle = Vehicle(), y=None, eps: float = 1e-7) -> np.ndarray:
    """Jacobian ``df/dy`` (8 x 8) of the equations of motion on a flat road, by central
    differences of the same kernel the integrators use. Default: at static equilibrium."""
    p, fast, act = _pack_vehicles(vehicle, 1, None)
    p = np.ascontiguousarray(p.T)
    y = np.zeros(8) if y is None else np.asarray(y, dtype=float)
    jac = np.empty((8, 8))
    for i in range(8):
        d = np.zeros(8)
        d[i] = eps
        jac[:, i] = (_rhs(p, fast, act, y + d, 0.0, 0.0, 0.0, 0.0)
                     - _rhs(p, fast, act, y - d, 0.0, 0.0, 0.0, 0.0)) / (2 * eps)  # fmt: skip
    return jac


def modes(vehicle: Vehicle = Vehicle()) -> list[dict]:
    """Natural frequencies (Hz) and damping ratios of the motion about static equilibrium,
    from the eigenvalues of :func:`jacobian` (the tangent dynamics), lowest first."""
    lam = np.linalg.eigvals(jacobian(vehicle))
    lam = lam[np.imag(lam) > 0]
    wn = np.abs(lam)
    order = np.argsort(wn)
    return [{"frequency_hz": float(wn[i] / (2 * np.pi)), "damping_ratio": float(-lam[i].real / wn[i]),
             "damped_frequency_hz": float(lam[i].imag / (2 * np.pi))} for i in order]  # fmt: skip
