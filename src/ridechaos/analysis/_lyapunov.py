"""Lyapunov exponents by the QR (Benettin) method on the tangent dynamics.

References: Benettin, Galgani, Giorgilli & Strelcyn, Meccanica 15 (1980) 9-30; Wolf, Swift,
Swinney & Vastano, Physica D 16 (1985) 285-317; Datseris & Parlitz, *Nonlinear Dynamics*
(Springer 2022), ch. 3.
"""

from __future__ import annotations

import numpy as np

from ridechaos.analysis._systems import MapSystem, ODESystem, rk4_flow


def lyapunov_spectrum(system, y0, *, dt=None, transient=0.0, total, k=None) -> np.ndarray:
    """lyapunov_spectrum(system, y0, *, dt=None, transient=0.0, total, k=None)

    The ``k`` largest Lyapunov exponents, in descending order.

    Parameters
    ----------
    system : ODESystem or MapSystem
        From :func:`ode`, :func:`map` or :func:`stroboscopic`.
    y0 : array_like, shape (n,)
        Initial state.
    dt : float
        RK4 step for an ODE (required); ignored for a map.
    transient : float
        Time (ODE) or iterations (map) discarded before averaging. Default 0.
    total : float
        Time (ODE) or iterations (map) averaged over.
    k : int, optional
        Number of exponents (default: all ``n``).

    Returns
    -------
    ndarray, shape (k,)
        Per unit time for an ODE, per iteration for a map. The tangent vectors are
        re-orthonormalised (QR) after every step / iteration.
    """
    y = np.atleast_1d(np.asarray(y0, dtype=float))
    n = y.size
    k = n if k is None else int(k)
    if not 1 <= k <= n:
        raise ValueError(f"k must be between 1 and the dimension {n}, got {k}")
    if total <= 0:
        raise ValueError(f"total must be > 0, got {total}")
    q = np.eye(n)[:, :k]
    sums = np.zeros(k)
    if isinstance(system, MapSystem):
        for _ in range(int(round(transient))):
            y = system.step(y)
        iterations = int(round(total))
        for _ in range(iterations):
            q = system.jacobian(y) @ q
            y = system.step(y)
            q, r = np.linalg.qr(q)
            sums += np.log(np.abs(np.diag(r)))
        return np.sort(sums / iterations)[::-1]
    if not isinstance(system, ODESystem):
        raise TypeError("system must come from ridechaos.analysis.ode(), map() or stroboscopic()")
    if dt is None or dt <= 0:
        raise ValueError("an ODE needs a time step dt > 0")
    t = 0.0
    n_tr = int(round(transient / dt))
    if n_tr:
        y = rk4_flow(system, 0.0, y, n_tr * dt, n_tr)
        t = n_tr * dt
    steps = int(round(total / dt))
    for _ in range(steps):
        y, q = rk4_flow(system, t, y, t + dt, 1, tangent=q)
        t += dt
        q, r = np.linalg.qr(q)
        sums += np.log(np.abs(np.diag(r)))
    return np.sort(sums / (steps * dt))[::-1]


def largest_lyapunov(system, y0, *, dt=None, transient=0.0, total) -> float:
    """largest_lyapunov(system, y0, *, dt=None, transient=0.0, total)

    The largest Lyapunov exponent (see :func:`lyapunov_spectrum`, with ``k = 1``)."""
    return float(lyapunov_spectrum(system, y0, dt=dt, transient=transient, total=total, k=1)[0])


def halfcar_spectrum(speed: float, vehicle=None, road=None, numerics=None, y0=None):
    """The full Lyapunov spectrum (8 exponents, 1/s, descending) of the half car at constant
    ``speed`` (m/s), over the record of ``numerics`` (after its transient), by eight shadow
    trajectories re-orthonormalised every excitation period.

    Returns ``(exponents, logs)``: ``logs`` (periods, 8) holds the per-period log stretches of
    the ordered QR directions, for convergence plots. NaN exponents if the run diverged.
    """
    from ridechaos.integrate import Numerics
    from ridechaos.integrate._api import SHADOW_SCALE, _pack_vehicles
    from ridechaos.integrate._strobe import spectrum_kernel
    from ridechaos.model import Vehicle
    from ridechaos.road import HumpField

    vehicle = vehicle or Vehicle()
    road = road or HumpField()
    numerics = numerics or Numerics()
    p, fast, act = _pack_vehicles(vehicle, 1, None)
    y = np.zeros(8) if y0 is None else np.asarray(y0, dtype=float)
    period = road.period / speed
    n0 = numerics.first_period(period)
    tab = road.strobe_table(numerics.steps_per_period, vehicle.wheelbase)
    nh = -1 if road.n_humps is None else int(road.n_humps)
    logs = np.full((numerics.periods, 8), np.nan)
    status = spectrum_kernel(y, float(speed), p[0], fast, act, tab["frac"], tab["zf"], tab["sf"],
                             tab["zr"], tab["sr"], tab["foff"], tab["roff"], tab["ds"], nh, n0,
                             numerics.periods, SHADOW_SCALE, 1e-6, logs,
                             None if fast and not act else True)  # fmt: skip
    if status != 0:
        return np.full(8, np.nan), logs
    rows = np.all(np.isfinite(logs), axis=1)
    return np.sort(logs[rows].sum(axis=0) / (rows.sum() * period))[::-1], logs


def extended_exponents(speeds, vehicle, road, numerics, rel: float = 0.1,
                       max_periods: int = 19200) -> dict:  # fmt: skip
    """Largest Lyapunov exponents whose record extends itself until they have converged.

    Each speed (m/s) runs its transient and ``numerics.periods`` recorded periods with a
    Lyapunov tangent; while the exponent's uncertainty (``lle_estimate``) is above ``rel`` times its
    magnitude, the speed runs again with a record four times as long (from the same start, so
    the tangent is never restarted and the estimate is the plain finite-time exponent of the
    longer record), up to ``max_periods``. Speeds run in lockstep; a speed stops when it has
    converged.

    Returns ``lle``, ``uncertainty``, ``periods`` (recorded periods used) and ``converged``
    (bool: the uncertainty got below ``rel |lle|``; False: the cap was reached first), arrays
    over the speeds.
    """
    from ridechaos.analysis._classify import lle_estimate
    from ridechaos.integrate import strobe_sweep

    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    lle = np.full(v.size, np.nan)
    unc = np.full(v.size, np.nan)
    conv = np.zeros(v.size, dtype=bool)
    used = np.zeros(v.size, dtype=np.int64)
    active = np.ones(v.size, dtype=bool)
    periods = int(numerics.periods)
    while np.any(active):
        idx = np.nonzero(active)[0]
        ds = strobe_sweep(v[idx], vehicle, road, numerics.replace(periods=periods), lyapunov=True)
        est, err = lle_estimate(ds["log_stretch"].values, road.period / v[idx])
        for k, i in enumerate(idx):
            lle[i], unc[i], used[i] = est[k], err[k], periods
            if np.isfinite(est[k]) and err[k] < rel * abs(est[k]):
                conv[i], active[i] = True, False
            elif not np.isfinite(est[k]) or 4 * periods > max_periods:
                active[i] = False
        periods *= 4
    return {"lle": lle, "uncertainty": unc, "periods": used, "converged": conv}
