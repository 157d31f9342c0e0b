"""Dynamical systems as objects the analyses accept: ODEs, maps, and stroboscopic maps.

Following DynamicalSystems.jl, the stroboscopic map of a periodically forced ODE is itself a
map, so every analysis of maps applies to it unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def _fd_jacobian(func, y, eps=1e-7):
    """Central-difference Jacobian of ``func(y)`` (shape n x n)."""
    y = np.asarray(y, dtype=float)
    n = y.size
    jac = np.empty((n, n))
    for i in range(n):
        h = eps * max(1.0, abs(y[i]))
        d = np.zeros(n)
        d[i] = h
        jac[:, i] = (np.asarray(func(y + d)) - np.asarray(func(y - d))) / (2 * h)
    return jac


def _fd_time(func, t, h):
    """Fourth-order central difference of ``func(t)`` in ``t`` (step ``h``)."""
    return (8.0 * (np.asarray(func(t + h), dtype=float) - np.asarray(func(t - h), dtype=float))
            - (np.asarray(func(t + 2 * h), dtype=float) - np.asarray(func(t - 2 * h), dtype=float))
            ) / (12.0 * h)  # fmt: skip


@dataclass(frozen=True)
class ODESystem:
    """``dy/dt = f(t, y)``; ``jac(t, y)`` optional (else central differences); ``switches(t, y)``
    optional: an array of functions whose zeros are where ``f`` has a kink (continuous, but its
    derivative jumps), at which the periodic-orbit tools split their steps; ``impacts(t, y)``
    optional: an array of functions whose crossings from negative to positive reset the state
    to ``reset(t, y, k)`` (``k`` the impact surface's index). ``dfdt``, ``switches_jac`` and
    ``reset_jac`` are the derivatives the exact tangent needs at a crossing; each is taken by
    central differences when omitted."""

    f: Callable
    jac: Callable | None = None
    switches: Callable | None = None
    impacts: Callable | None = None
    reset: Callable | None = None
    dfdt: Callable | None = None
    switches_jac: Callable | None = None
    impacts_jac: Callable | None = None
    reset_jac: Callable | None = None
    time_scale: float = 1.0
    kind = "ode"

    def rhs(self, t, y):
        return np.asarray(self.f(t, y), dtype=float)

    def jacobian(self, t, y):
        if self.jac is not None:
            return np.asarray(self.jac(t, y), dtype=float)
        return _fd_jacobian(lambda z: self.f(t, z), y)

    def rhs_t(self, t, y):
        """``df/dt`` at fixed ``y``."""
        if self.dfdt is not None:
            return np.asarray(self.dfdt(t, y), dtype=float)
        return _fd_time(lambda s: self.f(s, y), t, 1e-3 * self.time_scale)

    @property
    def nonsmooth(self) -> bool:
        return self.switches is not None or self.impacts is not None

    def surfaces(self, t, y):
        """All switching functions, kinks first, then impact surfaces, as one 1-d array."""
        parts = []
        if self.switches is not None:
            parts.append(np.atleast_1d(np.asarray(self.switches(t, y), dtype=float)))
        if self.impacts is not None:
            parts.append(np.atleast_1d(np.asarray(self.impacts(t, y), dtype=float)))
        return np.concatenate(parts) if parts else np.zeros(0)

    def n_switches(self, t, y) -> int:
        return 0 if self.switches is None else np.atleast_1d(self.switches(t, y)).size

    def surface_gradient(self, t, y, k, n_sw):
        """``(dg_k/dy, dg_k/dt)`` of surface ``k`` of :meth:`surfaces`."""
        impact = k >= n_sw
        func = self.impacts if impact else self.switches
        jac = self.impacts_jac if impact else self.switches_jac
        i = k - n_sw if impact else k

        def g(s, z):
            return float(np.atleast_1d(np.asarray(func(s, z), dtype=float))[i])

        if jac is not None:
            gy = np.atleast_2d(np.asarray(jac(t, y), dtype=float))[i]
        else:
            gy = _fd_jacobian(lambda z: np.array([g(t, z)]), y)[0]
        gt = float(_fd_time(lambda s: g(s, y), t, 1e-3 * self.time_scale))
        return gy, gt

    def jump(self, t, y, k):
        """The reset of impact surface ``k`` (its own index) and its derivatives
        ``(y+, dR/dy, dR/dt)``."""
        y_new = np.asarray(self.reset(t, y, k), dtype=float)
        if self.reset_jac is not None:
            ry = np.asarray(self.reset_jac(t, y, k), dtype=float)
        else:
            ry = _fd_jacobian(lambda z: self.reset(t, z, k), y)
        rt = _fd_time(lambda s: self.reset(s, y, k), t, 1e-3 * self.time_scale)
        return y_new, ry, rt


@dataclass(frozen=True)
class MapSystem:
    """``y_{n+1} = g(y_n)``; ``jac(y)`` optional (else central differences)."""

    g: Callable
    jac: Callable | None = None
    kind = "map"

    def step(self, y):
        return np.atleast_1d(np.asarray(self.g(y), dtype=float))

    def jacobian(self, y):
        if self.jac is not None:
            return np.atleast_2d(np.asarray(self.jac(y), dtype=float))
        return _fd_jacobian(lambda z: np.atleast_1d(self.g(z)), np.atleast_1d(y))


def ode(f: Callable, *, jac: Callable | None = None, switches: Callable | None = None,
        impacts: Callable | None = None, reset: Callable | None = None,
        dfdt: Callable | None = None, switches_jac: Callable | None = None,
        impacts_jac: Callable | None = None, reset_jac: Callable | None = None) -> ODESystem:
    """An ODE system ``dy/dt = f(t, y)`` (non-autonomous allowed), smooth or piecewise smooth.

    Parameters
    ----------
    f : callable ``f(t, y) -> array, shape (n,)``
        Plain Python or Numba.
    jac : callable ``jac(t, y) -> array, shape (n, n)``, optional
        The Jacobian ``df/dy``; central differences when omitted.
    switches : callable ``switches(t, y) -> array``, optional
        Switching functions: where one changes sign, ``f`` is continuous but not smooth (a
        damper's direction, a contact opening). :func:`periodic_orbit` and
        :func:`continue_orbit` end an RK4 sub-step at the located crossing, and the tangent
        takes the crossing time's dependence on the initial state into account, so the
        multipliers are the exact derivative of the map that is integrated (4th-order accurate).
    impacts : callable ``impacts(t, y) -> array``, optional
        Impact surfaces: where one goes from negative to positive, the state jumps to
        ``reset(t, y, k)`` (``k`` the surface's index in ``impacts``), e.g. a mass hitting a
        stop with a coefficient of restitution; the tangent crosses it with the jump's
        saltation (in its discrete form). Positive is the forbidden side.
    reset : callable ``reset(t, y, k) -> array, shape (n,)``
        Required with ``impacts``.
    dfdt, switches_jac, impacts_jac, reset_jac : callables, optional
        ``df/dt (t, y)``, ``d switches/dy (t, y)`` (shape (k, n)), ``d impacts/dy``, ``d reset/dy
        (t, y, k)``: the derivatives the tangent needs at a crossing. Central differences when
        omitted (accurate to about 1e-10 relative; analytic ones make the tangent exact to
        rounding). Time derivatives of the switching functions and resets are always taken
        by differences (exactly zero when they do not depend on ``t``).
    """
    if impacts is not None and reset is None:
        raise ValueError("impacts need a reset(t, y, k) giving the state after the impact")
    if reset is not None and impacts is None:
        raise ValueError("a reset needs impacts(t, y): the surfaces where it applies")
    return ODESystem(f, jac, switches, impacts, reset, dfdt, switches_jac, impacts_jac, reset_jac)


def map(g: Callable, *, jac: Callable | None = None) -> MapSystem:  # noqa: A001 - public name
    """A discrete map ``y -> g(y)``; ``jac(y)`` its Jacobian (central differences if omitted)."""
    return MapSystem(g, jac)


def rk4_flow(system: ODESystem, t0: float, y0, t1: float, steps: int, tangent=None):
    """Classic RK4 from ``t0`` to ``t1`` in ``steps`` steps, optionally carrying tangent
    vectors (columns of ``tangent``) along the variational equation ``Y' = J(t, y) Y``."""
    y = np.array(y0, dtype=float)
    q = None if tangent is None else np.array(tangent, dtype=float)
    h = (t1 - t0) / steps
    t = t0
    for _ in range(steps):
        if q is None:
            k1 = system.rhs(t, y)
            k2 = system.rhs(t + h / 2, y + h / 2 * k1)
            k3 = system.rhs(t + h / 2, y + h / 2 * k2)
            k4 = system.rhs(t + h, y + h * k3)
        else:
            k1, l1 = system.rhs(t, y), system.jacobian(t, y) @ q
            y2 = y + h / 2 * k1
            k2, l2 = system.rhs(t + h / 2, y2), system.jacobian(t + h / 2, y2) @ (q + h / 2 * l1)
            y3 = y + h / 2 * k2
            k3, l3 = system.rhs(t + h / 2, y3), system.jacobian(t + h / 2, y3) @ (q + h / 2 * l2)
            y4 = y + h * k3
            k4, l4 = system.rhs(t + h, y4), system.jacobian(t + h, y4) @ (q + h * l3)
            q = q + h / 6 * (l1 + 2 * l2 + 2 * l3 + l4)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    return y if q is None else (y, q)


def stroboscopic(system: ODESystem, period: float, *, steps: int = 256) -> MapSystem:
    """The stroboscopic map ``y(t) -> y(t + period)`` of a ``period``-periodic ODE, by RK4 with
    ``steps`` steps per period; its Jacobian comes from the variational equation."""

    def g(y):
        return rk4_flow(system, 0.0, y, period, steps)

    def jac(y):
        y = np.atleast_1d(np.asarray(y, dtype=float))
        return rk4_flow(system, 0.0, y, period, steps, tangent=np.eye(y.size))[1]

    return MapSystem(g, jac)
