"""Criticality of period doublings and tori: normal-form coefficients against systems whose
stroboscopic map is a chosen normal form in closed form.

Both systems are written in a rotating frame, so that their period map is known exactly, and
then seen through a nonlinear change of coordinates tangent to the identity (which leaves the
coefficient unchanged but gives the map quadratic terms, so that every term of the formulas is
exercised). Their Jacobians are taken by complex steps (exact to rounding), not by the
project's code.
"""

from __future__ import annotations

import numpy as np
import pytest

from ridechaos import analysis as an
from ridechaos.analysis._normal_form import normal_form

T = 1.0


def _complex_step_jac(f, n):
    def jac(t, y):
        y = np.asarray(y, dtype=float)
        return np.array([np.imag(f(t, y + 1e-30j * np.eye(n)[i])) / 1e-30 for i in range(n)]).T

    return jac


def _flip_family(b, kappa=0.5, c=1.0):
    """In a frame turning by pi per period, ``xi' = a xi + b xi^3``, ``eta' = -c eta``; the
    state is ``x = R(pi t / T) (xi, eta)`` seen through ``y = (x1, x2 + kappa x1^2)``. The
    period map is ``x1 -> -Xi_T(x1)``, ``Xi_T(x) = x + b T x^3 + ...`` at ``a = 0``: a period
    doubling at ``a = 0`` with normal form ``eta -> -eta - b T eta^3``, so ``c = -b T``
    (supercritical for ``b < 0``)."""
    w = np.pi / T

    def fam(a):
        def f(t, y):
            x1, x2 = y[0], y[1] - kappa * y[0] ** 2
            co, si = np.cos(w * t), np.sin(w * t)
            xi, eta = co * x1 + si * x2, -si * x1 + co * x2
            dxi, deta = a * xi + b * xi**3, -c * eta
            d1 = -w * x2 + co * dxi - si * deta
            d2 = w * x1 + si * dxi + co * deta
            return np.array([d1, d2 + 2 * kappa * x1 * d1])

        return an.ode(f, jac=_complex_step_jac(f, 2))

    return fam


def _torus_family(b, omega=2 * np.pi * 0.31, kappa=0.6, mu=0.4):
    """``z' = (a + i omega) z + b |z|^2 z`` (z = u1 + i u2) with a slaved third coordinate
    ``u3' = -u3 + u1 u2``, seen through ``y = (u1, u2 + kappa u1^2, u3 + mu u1 u2)``. The
    period map is ``z -> e^{i omega T} z (1 + b T |z|^2 + ...)`` at ``a = 0``; with the
    critical eigenvector of unit length, ``|z|^2 = 2 |w|^2`` in the normal form's coordinate,
    so ``d = 2 b T`` (supercritical for ``b < 0``)."""

    def fam(a):
        def f(t, y):
            u1 = y[0]
            u2 = y[1] - kappa * u1**2
            u3 = y[2] - mu * u1 * u2
            r2 = u1**2 + u2**2
            d1 = a * u1 - omega * u2 + b * r2 * u1
            d2 = omega * u1 + a * u2 + b * r2 * u2
            d3 = -u3 + u1 * u2
            return np.array([d1, d2 + 2 * kappa * u1 * d1, d3 + mu * (d1 * u2 + u1 * d2)])

        return an.ode(f, jac=_complex_step_jac(f, 3))

    return fam


@pytest.mark.parametrize("b", [-1.0, 1.0])
def test_period_doubling_criticality_is_the_closed_form_normal_forms(b):
    br = an.continue_orbit(_flip_family(b), [0.0, 0.0], parameter="a", start=-0.1, stop=0.1,
                           period=T, steps=32, ds_max=0.2)  # fmt: skip
    (pd,) = [x for x in br.bifurcations if x["kind"] == "period-doubling"]
    assert abs(pd["parameter"]) < 1e-6  # the RK4 map's doubling, 32 steps
    assert pd["coefficient"] == pytest.approx(-b * T, rel=1e-5)
    assert pd["criticality"] == ("supercritical" if b < 0 else "subcritical")


@pytest.mark.parametrize("b", [-1.0, 1.0])
def test_torus_criticality_is_the_closed_form_normal_forms(b):
    br = an.continue_orbit(_torus_family(b), [0.0, 0.0, 0.0], parameter="a", start=-0.1,
                           stop=0.1, period=T, steps=32, ds_max=0.2)  # fmt: skip
    (ns,) = [x for x in br.bifurcations if x["kind"] == "torus"]
    assert abs(ns["parameter"]) < 1e-7
    assert ns["coefficient"] == pytest.approx(2 * b * T, rel=1e-5)
    assert ns["criticality"] == ("supercritical" if b < 0 else "subcritical")


def test_normal_form_of_maps_with_quadratic_terms():
    """The logistic map's doubling at r = 3 (x* = 2/3): ``c = P''^2 / 4 = 9``, supercritical;
    a rotation with a cubic radial term seen through ``(u1, u2 + 0.7 u1^2)``: ``d = 2 b``."""
    def logistic(y, r):
        return r * y * (1 - y), np.array([[r * (1 - 2 * y[0])]]), 0.0

    nf = normal_form(logistic, np.array([2 / 3]), 3.0, "period-doubling")
    assert nf["coefficient"] == pytest.approx(9.0, rel=1e-9)
    assert nf["criticality"] == "supercritical"
    th, bb = 1.1, -0.3

    def rot(y):
        u0, u1 = y[0], y[1] - 0.7 * y[0] ** 2
        g = 1 + bb * (u0**2 + u1**2)
        v0, v1 = np.cos(th) * u0 * g - np.sin(th) * u1 * g, np.sin(th) * u0 * g + np.cos(th) * u1 * g
        return np.array([v0, v1 + 0.7 * v0**2])

    def ev(y, p):
        jac = np.array([np.imag(rot(y + 1e-30j * np.eye(2)[i])) / 1e-30 for i in range(2)]).T
        return rot(y), jac, 0.0

    nf = normal_form(ev, np.zeros(2), 0.0, "torus")
    assert nf["coefficient"] == pytest.approx(2 * bb, rel=1e-8)
    assert nf["criticality"] == "supercritical"
    with pytest.raises(ValueError, match="kind"):
        normal_form(ev, np.zeros(2), 0.0, "fold")
