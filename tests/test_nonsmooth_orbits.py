"""The generic orbit layer on piecewise-smooth systems: kinks (an asymmetric damper, a
one-sided spring) and impacts (a mass against a rigid stop), against references that share no
code with the project: the exact piecewise-linear solutions of ``tests/pwl_reference.py`` and,
for the discrete map itself, a split RK4 map written again here.
"""

from __future__ import annotations

import math

import numpy as np
import pwl_reference as ref
import pytest
from scipy.optimize import brentq

from ridechaos import analysis as an
from ridechaos.analysis._orbits import rk4_map_with_tangent

P = ref.oscillator_params()
T = 2 * np.pi / P["w"]
# stiffer forcing at a higher frequency: on every grid two of the four sub-steps that end on a
# kink (the exit from x > d, the damper's switch to rebound) have their last stage beyond it
PF = {**P, "c_c": 0.2, "c_r": 1.0, "k2": 1.2, "F": 3.0, "w": 1.9}
TF = 2 * np.pi / PF["w"]


def _oscillator(p=P, exact_derivatives=True):
    extra = {}
    if exact_derivatives:
        extra = {"dfdt": lambda t, y: np.array([0.0, -p["F"] * p["w"] * math.sin(p["w"] * t)]),
                 "switches_jac": lambda t, y: np.array([[0.0, 1.0], [1.0, 0.0]])}  # fmt: skip
    return an.ode(lambda t, y: ref.oscillator_rhs(t, y, p), jac=lambda t, y: ref.oscillator_jac(t, y, p),
                  switches=lambda t, y: ref.oscillator_switches(t, y, p), **extra)  # fmt: skip


def _sorted(mu):
    return np.sort_complex(np.asarray(mu, dtype=complex))


# -- an independent split RK4 map -------------------------------------------------------------

def _rk4(f, t, y, h):
    k1 = f(t, y)
    k2 = f(t + h / 2, y + h / 2 * k1)
    k3 = f(t + h / 2, y + h / 2 * k2)
    y4 = y + h * k3
    k4 = f(t + h, y4)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), y4


def split_rk4_map(f, g, y, period, steps, far=None):
    """RK4 with each step cut at the crossings of the kinks ``g`` (located by brentq on the
    sub-step's fraction). ``far`` (a list) collects, for every sub-step that ends on a kink,
    whether its last stage ``y + h k3`` lies beyond it."""
    y = np.array(y, dtype=float)
    h = period / steps
    for i in range(steps):
        t, t_end, entered = i * h, (i + 1) * h, None
        while True:
            y1, _ = _rk4(f, t, y, t_end - t)
            g0, g1 = np.array(g(t, y)), np.array(g(t_end, y1))
            if entered is not None:
                g0[entered[0]] = entered[1]
            hit = [k for k in range(g0.size) if g0[k] != 0 and np.sign(g0[k]) != np.sign(g1[k])]
            if not hit:
                y = y1
                break
            rest = t_end - t

            def gk(th, k, t=t, y=y, rest=rest):
                return g(t + th * rest, _rk4(f, t, y, th * rest)[0])[k]

            fr = {k: brentq(gk, 0.0, 1.0, args=(k,), xtol=1e-16, rtol=1e-15) for k in hit}
            k = min(fr, key=fr.get)
            ys, y4 = _rk4(f, t, y, fr[k] * rest)
            side = -np.sign(g0[k])
            if far is not None:
                far.append(bool(np.sign(g(t + fr[k] * rest, y4)[k]) == side))
            t, y, entered = t + fr[k] * rest, ys, (k, side)
    return y


# -- kinks ----------------------------------------------------------------------------------------

def test_reference_orbit_agrees_with_event_restarted_dop853():
    exact = ref.oscillator_orbit(P)
    other = ref.oscillator_orbit_dop853(P, exact["point"])
    np.testing.assert_allclose(_sorted(other["multipliers"]), _sorted(exact["multipliers"]), atol=1e-10)
    assert len(exact["crossings"]) == 4  # v = 0 twice, x = d twice


def test_multipliers_converge_at_fourth_order_with_stages_beyond_the_kinks():
    """A forced oscillator with an asymmetric damper (rebound 5x compression) and a one-sided
    spring, both surfaces crossed every period: the multipliers of the split RK4 map converge
    at 4th order to the exact piecewise-linear solution's, and on every grid two of the four
    sub-steps that end on a kink have their last stage on the far side (checked with the
    independent map). Without the crossing time's term in the tangent they converge at first
    order (the far stage's Jacobian enters with weight h / 6)."""
    exact = ref.oscillator_orbit(PF)
    system = _oscillator(PF)
    ns = np.array([64, 128, 256, 512])
    errs = []
    for n in ns:
        o = an.periodic_orbit(system, exact["point"], period=TF, steps=int(n))
        assert o.converged
        errs.append(np.max(np.abs(_sorted(o.multipliers) - _sorted(exact["multipliers"]))))
        far = []
        split_rk4_map(lambda t, y: ref.oscillator_rhs(t, y, PF),
                      lambda t, y: ref.oscillator_switches(t, y, PF), o.point, TF, int(n), far)
        assert far == [False, False, True, True], far
    order = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert order > 3.7, (errs, order)
    assert errs[2] < 1e-7, errs  # 256 steps


def test_the_tangent_is_the_derivative_of_the_map_that_is_integrated():
    """``M`` against central differences of the independent split RK4 map (1e-6 steps), with
    the analytic derivatives at the crossings and with their difference fallbacks."""
    exact = ref.oscillator_orbit(PF)
    y = exact["point"]
    steps = 128

    def mapped(z):
        return split_rk4_map(lambda t, yy: ref.oscillator_rhs(t, yy, PF),
                             lambda t, yy: ref.oscillator_switches(t, yy, PF), z, TF, steps)

    fd = np.column_stack([(mapped(y + e) - mapped(y - e)) / 2e-6 for e in 1e-6 * np.eye(2)])
    for exact_derivatives in (True, False):
        end, m, _ = rk4_map_with_tangent(_oscillator(PF, exact_derivatives), y, 0.0, TF, steps)
        np.testing.assert_allclose(end, mapped(y), atol=1e-13)
        np.testing.assert_allclose(m, fd, atol=2e-8)


def test_liouville_identity_holds_at_fourth_order_across_the_kinks():
    """``log det M`` against the quadrature of ``tr J``, whose stages at a kink are taken on the
    sub-step's own side: the residual falls at 4th order (at first order, were a far stage's
    Jacobian counted)."""
    exact = ref.oscillator_orbit(PF)
    res = [an.periodic_orbit(_oscillator(PF), exact["point"], period=TF, steps=n).liouville_residual
           for n in (64, 128, 256)]  # fmt: skip
    assert res[2] < 1e-7 and res[0] / res[2] > 100, res


def test_grazing_of_the_one_sided_spring_is_located_on_a_generic_branch():
    """Continued in the spring's clearance ``d``, the orbit stops touching the spring where its
    largest ``x`` equals ``d``: the branch reports a located ``grazing`` there (its crossings of
    ``x = d`` per period go from 2 to 0), within 1e-7 of the exact piecewise-linear value."""
    d_graz = ref.oscillator_grazing(P, param="d")

    def family(d):
        return _oscillator({**P, "d": d})

    start = d_graz - 0.05
    o = an.periodic_orbit(family(start), ref.oscillator_orbit({**P, "d": start})["point"], period=T,
                          steps=256)  # fmt: skip
    br = an.continue_orbit(family, o.point, parameter="d", start=start, stop=d_graz + 0.05,
                           period=T, steps=256, ds_max=0.1)  # fmt: skip
    grazings = [b for b in br.bifurcations if b["kind"] == "grazing"]
    assert len(grazings) == 1 and grazings[0]["located"], br.bifurcations
    g = grazings[0]
    assert g["parameter"] == pytest.approx(d_graz, abs=1e-7)
    assert g["events_before"][1] == 2 and br.events[-1][1] == 0
    assert br.events[0] == (2, 2)


# -- impacts --------------------------------------------------------------------------------------

IP = ref.impact_params()
TI = 2 * np.pi / IP["w"]


def _impact(p=IP):
    return an.ode(lambda t, y: ref.impact_rhs(t, y, p), jac=lambda t, y: ref.impact_jac(t, y, p),
                  impacts=lambda t, y: np.array([ref.impact_surface(t, y, p)]),
                  reset=lambda t, y, k: ref.impact_reset(t, y, p),
                  reset_jac=lambda t, y, k: ref.impact_reset_jac(t, y, p))  # fmt: skip


def test_impact_oscillator_orbit_and_multipliers_are_the_closed_forms():
    """The period-1 one-impact orbit of the harmonically forced impact oscillator: its point
    and multipliers (through the impact's saltation matrix) converge at 4th order to the closed
    form; the event signature is one impact per period."""
    exact = ref.impact_orbit(IP)
    other = ref.impact_orbit_dop853(IP, exact["point"])
    np.testing.assert_allclose(_sorted(other["multipliers"]), _sorted(exact["multipliers"]), atol=1e-9)
    ns = np.array([64, 128, 256, 512])
    errs, pts = [], []
    for n in ns:
        o = an.periodic_orbit(_impact(), exact["point"], period=TI, steps=int(n))
        assert o.converged
        errs.append(np.max(np.abs(_sorted(o.multipliers) - _sorted(exact["multipliers"]))))
        pts.append(np.max(np.abs(o.point - exact["point"])))
    for e in (errs, pts):
        assert -np.polyfit(np.log(ns), np.log(e), 1)[0] > 3.5, (errs, pts)
    assert errs[2] < 1e-7
    o = an.periodic_orbit(_impact(), exact["point"], period=TI, steps=256)
    assert o.liouville_residual < 1e-7  # det of the saltation: e^2
    from ridechaos.analysis._orbits import rk4_map_events

    assert rk4_map_events(_impact(), o.point, 0.0, TI, 256) == (1,)


def test_impact_oscillator_grazing_is_located_on_a_branch():
    """Continued in the stop's position ``d`` from beyond the free orbit's reach towards it, the
    orbit first touches the stop at the closed form's ``d*``: a located ``grazing`` within 1e-8
    of it at 128 steps. On the impacting side the multipliers grow like 1 / (d* - d), so the
    continuation stalls just short of it; the grazing is located from the free side, where
    the largest ``x`` along the orbit reaches ``d``. A stop reached and left within one step is
    an impact too (it would otherwise put the grazing where a grid point first reaches it)."""
    d_graz = ref.impact_grazing(IP, param="d")

    def family(d):
        return _impact({**IP, "d": d})

    free = an.periodic_orbit(family(d_graz + 0.02), [0.0, 0.0], period=TI, steps=128)
    br = an.continue_orbit(family, free.point, parameter="d", start=d_graz + 0.02,
                           stop=d_graz - 0.02, period=TI, steps=128)  # fmt: skip
    assert br.events[0] == (0,)
    grazings = [b for b in br.bifurcations if b["kind"] == "grazing"]
    assert len(grazings) == 1 and grazings[0]["located"], br.bifurcations
    g = grazings[0]
    assert g["parameter"] == pytest.approx(d_graz, abs=1e-8)
    assert tuple(g["events_before"]) == (0,) and tuple(g["events_after"]) == (1,)


def test_impacts_need_a_reset_and_a_reset_needs_impacts():
    with pytest.raises(ValueError, match="reset"):
        an.ode(lambda t, y: y, impacts=lambda t, y: y[:1])
    with pytest.raises(ValueError, match="impacts"):
        an.ode(lambda t, y: y, reset=lambda t, y, k: y)
