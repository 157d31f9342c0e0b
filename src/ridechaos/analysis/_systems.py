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


@dataclass(frozen=True)
class ODESystem:
    """``dy/dt = f(t, y)``; ``jac(t, y)`` optional (else central differences); ``switches(t, y)``
    optional: an array of functions whose zeros are where ``f`` has a kink (continuous, but its
    derivative jumps), at which the periodic-orbit tools split their steps."""

    f: Callable
    jac: Callable | None = None
    switches: Callable | None = None
    kind = "ode"

    def rhs(self, t, y):
        return np.asarray(self.f(t, y), dtype=float)

    def jacobian(self, t, y):
        if self.jac is not None:
            return np.asarray(self.jac(t, y), dtype=float)
        return _fd_jacobian(lambda z: self.f(t, z), y)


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


def ode(f: Callable, *, jac: Callable | None = None,
        switches: Callable | None = None) -> ODESystem:  # fmt: skip
    """An ODE system ``dy/dt = f(t, y)`` (non-autonomous allowed).

    Parameters
    ----------
    f : callable ``f(t, y) -> array, shape (n,)``
        Plain Python or Numba.
    jac : callable ``jac(t, y) -> array, shape (n, n)``, optional
        The Jacobian ``df/dy``; central differences when omitted.
    switches : callable ``switches(t, y) -> array``, optional
        Switching functions: where one changes sign, ``f`` is continuous but not smooth (a
        damper's direction, a contact opening). :func:`periodic_orbit` and
        :func:`continue_orbit` split their RK4 steps at those instants, which keeps the
        multipliers 4th-order accurate.
    """
    return ODESystem(f, jac, switches)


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
