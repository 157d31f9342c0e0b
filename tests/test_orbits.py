"""Periodic orbits and continuation on known answers, and on the half car."""

import numpy as np
import pytest

import ridechaos as rc
from ridechaos import analysis as an

ZETA, OMEGA, FORCING = 0.05, 2 * np.pi, 2 * np.pi * 1.7


def _oscillator():
    return an.ode(lambda t, y: np.array([y[1], -2 * ZETA * OMEGA * y[1] - OMEGA**2 * y[0]
                                         + np.cos(FORCING * t)]),
                  jac=lambda t, y: np.array([[0.0, 1.0], [-(OMEGA**2), -2 * ZETA * OMEGA]]))  # fmt: skip


def test_linear_forced_oscillator_multipliers_are_exp_of_its_eigenvalues():
    period = 2 * np.pi / FORCING
    orb = an.periodic_orbit(_oscillator(), [0.0, 0.0], period=period, steps=2048)
    assert orb.converged and orb.iterations <= 3 and orb.residual < 1e-14
    wd = OMEGA * np.sqrt(1 - ZETA**2)
    exact = np.exp((-ZETA * OMEGA + 1j * wd) * period)
    np.testing.assert_allclose(np.sort_complex(orb.multipliers),
                               np.sort_complex([exact, exact.conjugate()]), rtol=0, atol=1e-10)  # fmt: skip
    np.testing.assert_allclose(orb.floquet_exponents, -ZETA * OMEGA, rtol=1e-9)
    assert orb.stable and orb.liouville_residual < 1e-8
    # the orbit is the forced response: amplitude 1 / |omega^2 - w^2 + 2 i zeta omega w|
    amp = 1 / abs(OMEGA**2 - FORCING**2 + 2j * ZETA * OMEGA * FORCING)
    sol = [orb.point]
    assert abs(np.hypot(sol[0][0], sol[0][1] / FORCING) - amp) < 1e-8 * amp


def _mathieu(a, q=1.0):
    return an.ode(lambda t, y: np.array([y[1], -(a - 2 * q * np.cos(2 * t)) * y[0]]),
                  jac=lambda t, y: np.array([[0.0, 1.0], [-(a - 2 * q * np.cos(2 * t)), 0.0]]))  # fmt: skip


def test_mathieu_stability_boundaries_at_q_1():
    """DLMF 28 / Abramowitz and Stegun table 20.1, q = 1: mu = +1 at a_0 = -0.4551386041 and
    b_2 = 3.9170247730, mu = -1 at b_1 = -0.1102488170 and a_1 = 1.8591080725."""
    br = an.continue_orbit(_mathieu, [0.0, 0.0], parameter="a", start=-1.0, stop=4.0,
                           period=np.pi, steps=256)  # fmt: skip
    assert br.reached
    found = [(b["kind"], b["parameter"]) for b in br.bifurcations]
    want = [("fold", -0.4551386041), ("period-doubling", -0.1102488170),
            ("period-doubling", 1.8591080725), ("fold", 3.9170247730)]  # fmt: skip
    assert [k for k, _ in found] == [k for k, _ in want]
    for (_, got), (_, exp) in zip(found, want, strict=True):
        assert got == pytest.approx(exp, abs=1e-7)
    for b in br.bifurcations:  # a multiplier sits on +1 or -1 there
        mu = np.array(b["multipliers"])[:, 0]
        target = 1.0 if b["kind"] == "fold" else -1.0
        assert np.min(np.abs(mu - target)) < 1e-4


def test_test_functions_tell_a_torus_from_a_neutral_saddle():
    torus = an.bifurcation_test_functions(np.array([1.01 * np.exp(0.3j), 1.01 * np.exp(-0.3j), 0.5]))
    assert torus["torus"] == pytest.approx(0.01)
    saddle = an.bifurcation_test_functions(np.array([2.0, 0.5, 0.3]))  # product 1, but real
    assert np.isnan(saddle["torus"])
    assert an.bifurcation_test_functions(np.array([1.0 + 1e-3, 0.5]))["fold"] < 0
    assert an.bifurcation_test_functions(np.array([-1.0 - 1e-3, 0.5]))["period-doubling"] < 0


def test_bad_shooting_arguments():
    with pytest.raises(ValueError, match="period must be"):
        an.periodic_orbit(_oscillator(), [0, 0], period=-1.0)
    with pytest.raises(ValueError, match="n must be"):
        an.periodic_orbit(_oscillator(), [0, 0], period=1.0, n=0)


# -- the half car -------------------------------------------------------------------------------

def test_halfcar_jacobian_is_the_derivative_of_the_accelerations():
    from ridechaos.integrate._api import _pack_vehicles
    from ridechaos.integrate._jacobian import jacobian_rows
    from ridechaos.integrate._reference import _rhs

    rng = np.random.default_rng(3)
    for law in rc.FORCE_LAWS:
        veh = rc.Vehicle(force_law=law, c_f2u=800.0, c_r2d=200.0)
        gains = rng.normal(0, 500, size=(2, 8))
        p, fast, act = _pack_vehicles(veh, 1, rc.ActiveForces(gains))
        pt = np.ascontiguousarray(p.T)
        for _ in range(100):
            y = rng.normal(0, [0.02, 0.3, 0.05, 0.3, 0.01, 0.5, 0.01, 0.5])
            road = (0.002, 0.1, -0.001, -0.2)
            jr = np.empty((4, 8))
            jacobian_rows(pt, 0, fast, act, y, *road, jr)
            fd = np.empty((4, 8))
            for i in range(8):
                e = np.zeros(8)
                e[i] = 1e-7
                fd[:, i] = (_rhs(pt, fast, act, y + e, *road)
                            - _rhs(pt, fast, act, y - e, *road))[[1, 3, 5, 7]] / 2e-7  # fmt: skip
            np.testing.assert_allclose(jr, fd, rtol=1e-5, atol=1e-4 * np.max(np.abs(fd)))


def test_halfcar_jacobian_includes_the_bump_and_rebound_stops():
    """The passenger car with its suspensions pushed into the bump stops and pulled onto the
    rebound stops: the analytic Jacobian still is the derivative (the stops' PCHIP slope enters
    the spring's stiffness); states stay 1 mm clear of a stop's engagement kink."""
    from ridechaos.integrate._api import _pack_vehicles
    from ridechaos.integrate._jacobian import jacobian_rows
    from ridechaos.integrate._reference import _rhs

    car = rc.vehicle_preset("passenger-car")
    p, fast, act = _pack_vehicles(car, 1, None)
    assert act  # the stops take the general path
    pt = np.ascontiguousarray(p.T)
    rng = np.random.default_rng(5)
    road = (0.0, 0.0, 0.0, 0.0)
    n_engaged = 0
    for target in (-0.075, -0.09, -0.11, 0.085, 0.1, 0.13, 0.0):  # suspension extension [m]
        for _ in range(20):
            y = rng.normal(0, [0.002, 0.3, 0.002, 0.3, 0.002, 0.5, 0.002, 0.5])
            y[0] += target  # both suspensions extended by about `target`
            d = np.array([y[0] - car.l_f * np.sin(y[2]) - y[4], y[0] + car.l_r * np.sin(y[2]) - y[6]])
            if np.any(np.abs(-d - car.stop_jounce) < 1e-3) or np.any(np.abs(d - car.stop_rebound) < 1e-3):
                continue
            n_engaged += int(np.any(-d > car.stop_jounce) or np.any(d > car.stop_rebound))
            jr = np.empty((4, 8))
            jacobian_rows(pt, 0, fast, act, y, *road, jr)
            fd = np.empty((4, 8))
            for i in range(8):
                e = np.zeros(8)
                e[i] = 1e-8
                fd[:, i] = (_rhs(pt, fast, act, y + e, *road)
                            - _rhs(pt, fast, act, y - e, *road))[[1, 3, 5, 7]] / 2e-8  # fmt: skip
            np.testing.assert_allclose(jr, fd, rtol=1e-5, atol=1e-5 * np.max(np.abs(fd)))
    assert n_engaged > 50


def test_halfcar_orbits_batched_equal_one_at_a_time_and_match_the_sweep():
    speeds = rc.kmh_to_ms(np.array([30.0, 54.2, 80.0, 100.0]))
    ds = an.halfcar_orbits(speeds)
    assert ds["converged"].all() and ds["stable"].all()
    assert int(ds["iterations"].max()) <= 5
    for i, v in enumerate(speeds):
        one = an.halfcar_orbits([v])
        np.testing.assert_allclose(one["point"].values[0], ds["point"].values[i], rtol=0,
                                   atol=1e-13)  # fmt: skip
    # the sections of a 60 s run from rest sit on the orbit, up to the transient's remainder
    sec = rc.strobe_sweep(speeds, numerics=rc.Numerics(periods=2))["section"].values[:, -1]
    scale = np.max(np.abs(ds["point"].values), axis=0)
    assert np.max(np.abs(sec - ds["point"].values) / scale) < 1e-4
    # Floquet exponent = the slowest decay rate = the Lyapunov exponent of docs/analysis.md
    rate = min(m["damping_ratio"] * 2 * np.pi * m["frequency_hz"]
               for m in rc.integrate.modes(rc.Vehicle()))  # fmt: skip
    np.testing.assert_allclose(ds["floquet_exponent"].values, -rate, rtol=0.02)
    # the discrete map against the flow, 4th order in the step, below 1e-8 (30 km/h refined)
    assert np.all(ds["liouville_residual"].values < 1e-8)


def test_orbits_refine_their_steps_until_the_liouville_identity_holds_to_1e_8():
    """With 256 steps per period the map's volume contraction departs from the flow's by 2e-8
    at 30 km/h (the longest steps). The orbit is then solved again with 512 steps, and its
    multipliers move towards those of a 4096-step map; at 100 km/h 256 steps suffice."""
    speeds = rc.kmh_to_ms(np.array([30.0, 100.0]))
    raw = an.halfcar_orbits(speeds, liouville_tol=None)
    assert raw["steps_per_period"].values.tolist() == [256, 256]
    assert raw["liouville_residual"].values[0] > 1e-8  # the need for it
    ds = an.halfcar_orbits(speeds)
    assert ds["converged"].all()
    assert ds["steps_per_period"].values.tolist() == [512, 256]
    assert np.all(ds["liouville_residual"].values < 1e-8)
    np.testing.assert_array_equal(ds["point"].values[1], raw["point"].values[1])
    _, ref = _halfcar_mu(30.0, 4096)

    def mu(d):
        return np.sort_complex(d["multipliers_re"].values[0] + 1j * d["multipliers_im"].values[0])

    assert np.max(np.abs(mu(ds) - ref)) < 0.1 * np.max(np.abs(mu(raw) - ref))
    with pytest.raises(ValueError, match="liouville_tol must be > 0"):
        an.halfcar_orbits(speeds, liouville_tol=0.0)


def _halfcar_mu(speed_kmh, steps, vehicle=rc.Vehicle(), road=rc.HumpField(), split=True):
    ds = an.halfcar_orbits([rc.kmh_to_ms(speed_kmh)], vehicle, road,
                           rc.Numerics(steps_per_period=steps), split=split,
                           liouville_tol=None)  # fmt: skip
    assert bool(ds["converged"].values[0])
    return ds, np.sort_complex(ds["multipliers_re"].values[0] + 1j * ds["multipliers_im"].values[0])


def _map_differences(hmap, y, v, rel):
    """Central differences of the half car's map at ``y``, speed ``v``: the tangent's check."""
    fd = np.empty((8, 8))
    for j in range(8):
        d = rel * max(1e-2, abs(y[j]))
        e = np.zeros(8)
        e[j] = d
        fd[:, j] = (hmap.evaluate_batch(y + e, [v])[0][0] - hmap.evaluate_batch(y - e, [v])[0][0]) / (2 * d)
    return fd


def _order(steps, errors):
    return -np.polyfit(np.log(steps), np.log(errors), 1)[0]


def test_halfcar_multipliers_converge_at_fourth_order_with_steps_cut_at_the_damper_kinks():
    """At 30 km/h on the paper's humps each damper changes direction twice a period (the
    asymmetric damper's kink). With the steps cut at the located instants the multipliers and
    the Liouville residual fall 16x per halving of the step; the constant-speed kernel's map,
    whose steps straddle the kinks, gives multipliers that do not converge in this range."""
    _, ref = _halfcar_mu(30.0, 4096)
    steps = np.array([128, 256, 512, 1024])
    runs = [_halfcar_mu(30.0, int(n)) for n in steps]
    assert all(ds["events"].values[0].tolist() == [0, 0, 2, 2, 0, 0] for ds, _ in runs)
    errors = [np.max(np.abs(mu - ref)) for _, mu in runs]
    assert _order(steps, errors) > 3.8, errors
    liouville = [float(ds["liouville_residual"].values[0]) for ds, _ in runs]
    assert _order(steps, liouville) > 3.8 and liouville[2] < 1e-8, liouville
    _, plain = _halfcar_mu(30.0, 1024, split=False)
    assert np.max(np.abs(plain - ref)) > 1e4 * errors[-1]


def test_the_tangent_is_the_derivative_of_the_map_at_a_power_law_touchdown():
    """The paper's 1.25 tyre law at 29.5 km/h on 42 mm humps, where each tyre leaves the road
    once a period: the tangent (with the crossings' dependence on the state taken through the
    discrete sub-steps) agrees with central differences of the map, and Newton needs 4 steps."""
    from ridechaos.analysis._halfcar_orbits import HalfCarMap

    road = rc.HumpField(h=0.042)
    ds, _ = _halfcar_mu(29.5, 256, road=road)
    assert ds["events"].values[0].tolist()[:2] == [1, 1] and int(ds["iterations"][0]) <= 4
    hmap = HalfCarMap(road=road)
    y, v = ds["point"].values[0], rc.kmh_to_ms(29.5)
    m = hmap.evaluate_batch(y, [v])[1][0]
    fd = _map_differences(hmap, y, v, 1e-5)
    assert np.max(np.abs(fd - m)) < 1e-7 * np.max(np.abs(m))


def test_bump_stop_engagements_are_switches_too():
    """Stops 5 mm from the static position engage on the 15 mm humps at 29.5 km/h (a kink in
    the suspension force: the stop's force starts from zero). With the steps cut there the
    multipliers converge at 4th order; without, they do not. Each engagement is an event."""
    veh = rc.Vehicle(stop_jounce=0.005, stop_rebound=0.005)
    _, ref = _halfcar_mu(29.5, 4096, veh)
    steps = np.array([128, 256, 512, 1024])
    runs = [_halfcar_mu(29.5, int(n), veh) for n in steps]
    ev = runs[0][0]["events"].values[0]
    assert ev[4] >= 1 and ev[5] >= 1, ev
    errors = [np.max(np.abs(mu - ref)) for _, mu in runs]
    assert _order(steps, errors) > 3.8, errors
    _, plain = _halfcar_mu(29.5, 1024, veh, split=False)
    assert np.max(np.abs(plain - ref)) > 1e4 * errors[-1]
    free = _halfcar_mu(29.5, 256)[0]["events"].values[0]
    assert free[4] == free[5] == 0


def test_a_damped_tyre_touching_down_is_crossed_by_its_saltation_matrix():
    """Unilateral tyres with a linear law and 300 N s/m of damping, at 29.5 km/h on 50 mm
    humps: each wheel leaves the road once a period, and where it lands the tyre force jumps
    from 0 to ``-c e'``. The tangent takes the located crossing's dependence on the state (the
    saltation matrix, in the limit of small steps): it is the derivative of the map (central
    differences agree) and the multipliers converge at 4th order."""
    from ridechaos.analysis._halfcar_orbits import HalfCarMap

    veh = rc.Vehicle(n_f1=1.0, n_r1=1.0, k_f1=95800.0, k_r1=95800.0, c_f1=300.0, c_r1=300.0)
    road = rc.HumpField(h=0.05)
    _, ref = _halfcar_mu(29.5, 4096, veh, road)
    steps = np.array([128, 256, 512, 1024])
    runs = [_halfcar_mu(29.5, int(n), veh, road) for n in steps]
    for ds, _ in runs:
        assert ds["events"].values[0].tolist()[:2] == [1, 1] and int(ds["saltations"][0]) == 2
    errors = [np.max(np.abs(mu - ref)) for _, mu in runs]
    assert _order(steps, errors) > 3.8, errors
    hmap = HalfCarMap(veh, road, rc.Numerics(steps_per_period=256))
    y, v = runs[1][0]["point"].values[0], rc.kmh_to_ms(29.5)
    m = hmap.evaluate_batch(y, [v])[1][0]
    fd = _map_differences(hmap, y, v, 1e-6)
    assert np.max(np.abs(fd - m)) < 1e-6 * np.max(np.abs(m))


def test_floquet_and_lyapunov_exponents_agree_on_the_half_car():
    speeds = rc.kmh_to_ms(np.array([40.0, 70.0]))
    orb = an.halfcar_orbits(speeds)
    sweep = an.constant_sweep(speeds)
    lle, unc = sweep["lle"].values, sweep["lle_uncertainty"].values
    assert np.all(np.abs(orb["floquet_exponent"].values - lle) <= 3 * unc + 0.01)


def test_halfcar_branch_has_no_bifurcation_on_the_papers_humps():
    br = an.continue_halfcar("speed", rc.kmh_to_ms(30.0), rc.kmh_to_ms(100.0))
    assert br.reached and np.all(br.stable)
    assert br.max_modulus().max() < 0.995
    assert [b for b in br.bifurcations if b["kind"] != "grazing"] == []


def test_period_one_orbit_loses_stability_in_a_torus_bifurcation_near_the_wheel_hop():
    """At 29.5 km/h the period-1 orbit is stable up to 43.7 mm humps; there a complex pair of
    multipliers leaves the unit circle (Neimark-Sacker): the way into the quasi-periodic /
    chaotic tongue of docs/comfort.md. The tyres start to leave the road before that (grazing)."""
    br = an.continue_halfcar("hump-height", 0.01, 0.08, speed=rc.kmh_to_ms(29.5))
    kinds = [b["kind"] for b in br.bifurcations]
    assert "torus" in kinds and "grazing" in kinds
    torus = next(b for b in br.bifurcations if b["kind"] == "torus")
    assert 0.04 < torus["parameter"] < 0.047
    # supercritical: past it the motion settles on a small invariant circle whose size grows
    # like the square root of the distance (sections' spread 0.029, 0.075, 0.118 over 400
    # periods at 43.8, 44.2, 45.0 mm after a 400 s transient), not a jump to a far attractor
    assert torus["criticality"] == "supercritical" and torus["coefficient"] < 0
    first_grazing = next(b for b in br.bifurcations if b["kind"] == "grazing")
    assert first_grazing["parameter"] < torus["parameter"] and first_grazing["located"]
    # located: just below it the orbit keeps both tyres on the road, just above the rear leaves
    h = first_grazing["parameter"]
    # (the branch's own map, 256 steps: a refined map grazes at a slightly other height)
    sides = [an.halfcar_orbits([rc.kmh_to_ms(29.5)], road=rc.HumpField(h=h * f),
                               liouville_tol=None)["events"].values[0]
             for f in (1 - 1e-7, 1 + 1e-7)]  # fmt: skip
    assert sides[0].tolist() == list(first_grazing["events_before"]) == [0, 0, 2, 2, 0, 0]
    assert sides[1].tolist() == list(first_grazing["events_after"]) == [0, 1, 2, 2, 0, 0]
    mu = np.array(torus["multipliers"])
    assert abs(abs(complex(*mu[0])) - 1) < 1e-6 and abs(mu[0][1]) > 1e-3


def _asymmetric_damper(switches):
    w, forcing, zeta = 2 * np.pi, 2 * np.pi * 1.3, 0.1

    def c(v):
        return 2 * zeta * w * (1.6 if v > 0 else 0.4)  # rebound 4x compression

    return an.ode(lambda t, y: np.array([y[1], -c(y[1]) * y[1] - w**2 * y[0] + np.cos(forcing * t)]),
                  jac=lambda t, y: np.array([[0.0, 1.0], [-(w**2), -c(y[1])]]),
                  switches=(lambda t, y: np.array([y[1]])) if switches else None), 1 / 1.3  # fmt: skip


def test_asymmetric_damper_multipliers_converge_at_fourth_order_with_split_steps():
    """The damper's kink (continuous force, jumping derivative) is a switching surface: with the
    steps split there the multipliers converge at 4th order; without, they do not converge at
    all in this range (the tangent of a step that straddles the kink mixes both sides)."""
    sys_split, period = _asymmetric_damper(True)
    ref = np.sort_complex(an.periodic_orbit(sys_split, [0, 0], period=period, steps=1024).multipliers)
    # an independent reference (DOP853 with event location, variational equations): 0.05193747 +- 0.6142936 i
    np.testing.assert_allclose(ref, np.sort_complex([0.05193747 + 0.6142936j, 0.05193747 - 0.6142936j]),
                               atol=2e-8)  # fmt: skip
    ns = np.array([16, 32, 64, 128])
    errs = [np.max(np.abs(np.sort_complex(an.periodic_orbit(sys_split, [0, 0], period=period,
                                                          steps=int(n)).multipliers) - ref))
            for n in ns]  # fmt: skip
    order = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert order > 3.7, (errs, order)
    sys_plain, _ = _asymmetric_damper(False)
    plain = np.sort_complex(an.periodic_orbit(sys_plain, [0, 0], period=period, steps=128).multipliers)
    assert np.max(np.abs(plain - ref)) > 100 * errs[-1]


def test_quasi_static_reading_rides_the_continued_orbit():
    """The quasi-static reading of the reproduction: the period-1 orbit followed by Newton
    along the pass's direction, each speed simulated from the orbit in the periodic regime. On
    the paper's humps it is the orbit itself (no drift), and the sequential sweep's sections
    (60 s transients) end on it up to the transient's remainder."""
    from ridechaos.analysis._bifurcation import quasi_static_sweep

    speeds = rc.kmh_to_ms(np.array([35.0, 55.0, 75.0, 95.0]))
    qs = quasi_static_sweep(speeds, mode="down")
    assert list(qs["speed_kmh"].values) == [95.0, 75.0, 55.0, 35.0]
    assert qs["from_orbit"].all() and set(qs["motion_class"].values) == {"period-1"}
    assert float(qs["section_drift"].max()) < 1e-12
    assert float(qs["orbit_max_modulus"].max()) < 1.0
    seq = an.constant_sweep(speeds, mode="down")
    scale = np.max(np.abs(seq["section"].values[:, -1]), axis=0)
    err = np.abs(qs["section"].values[:, -1] - seq["section"].values[:, -1]) / scale
    assert err.max() < 1e-5
    assert qs.attrs["reading"] == "continuation"


def test_quasi_static_reading_leaves_an_orbit_that_lost_stability():
    """On 50 mm humps the period-1 orbit loses stability near 28 km/h (the torus of the test
    above): from there on a slow pass cannot ride it, and the reading is the sequential sweep.
    A finite field has no orbit: the reading is the sequential sweep throughout, the same bits."""
    from ridechaos.analysis._bifurcation import quasi_static_sweep

    road = rc.HumpField(h=0.05)
    speeds = rc.kmh_to_ms(np.array([25.0, 26.0, 27.0, 28.0, 29.0]))
    qs = quasi_static_sweep(speeds, road=road, mode="up")
    on = qs["from_orbit"].values
    k = int(np.argmin(on))
    assert on[:k].all() and not on[k:].any() and 0 < k < on.size
    assert qs["orbit_max_modulus"].values[k] >= 1.0
    assert np.all(qs["orbit_max_modulus"].values[:k] < 1.0)
    assert "period-1" not in set(qs["motion_class"].values[k:])
    finite = rc.HumpField(n_humps=40)
    few = rc.kmh_to_ms(np.array([40.0, 60.0]))
    num = rc.Numerics(transient=2.0, periods=20)
    a = quasi_static_sweep(few, road=finite, numerics=num, mode="up")
    b = an.constant_sweep(few, road=finite, numerics=num, mode="up")
    assert not a["from_orbit"].any()
    np.testing.assert_array_equal(a["section"].values, b["section"].values)


def _duffing(g, w=1.2):
    """The two-well forced Duffing oscillator y'' + 0.3 y' - y + y^3 = g cos(1.2 t)."""
    return an.ode(lambda t, y: np.array([y[1], -0.3 * y[1] + y[0] - y[0] ** 3 + g * np.cos(w * t)]),
                  jac=lambda t, y: np.array([[0.0, 1.0], [1 - 3 * y[0] ** 2, -0.3]]))  # fmt: skip


def test_branch_switching_at_period_doublings_of_a_forced_duffing_oscillator():
    """Continuing the right-well orbit in the forcing amplitude finds a period doubling; the
    switch onto the period-2 branch gives true period-2 orbits whose two points split like the
    pitchfork's normal form, a^2 / (g - g*) constant; that branch is stable at first and doubles
    again further on (the start of the cascade), and a second switch gives period 4."""
    from ridechaos.analysis._orbits import rk4_map_with_tangent

    period, steps = 2 * np.pi / 1.2, 128
    o = an.periodic_orbit(_duffing(0.2), [1.0, 0.0], period=period, steps=steps)
    br = an.continue_orbit(_duffing, o.point, parameter="g", start=0.2, stop=0.3, period=period,
                           steps=steps)  # fmt: skip
    pd = [b for b in br.bifurcations if b["kind"] == "period-doubling"]
    assert len(pd) == 1
    g1 = pd[0]["parameter"]
    # the normal form says supercritical, and the switched branch agrees: the period-2 orbits
    # exist past g* (where the period-1 orbit is unstable) and are stable there
    assert pd[0]["criticality"] == "supercritical" and pd[0]["coefficient"] > 0
    b2 = an.switch_branch(_duffing, pd[0], stop=0.3, period=period, steps=steps, parameter="g")
    dp = b2.parameter[1:] - g1
    assert np.all(dp > 0)  # supercritical here: the period-2 orbits exist past g*
    amp, ratio = [], []
    for y, g in zip(b2.points[1:], b2.parameter[1:], strict=True):
        p1 = rk4_map_with_tangent(_duffing(g), y, 0.0, period, steps, 1)[0]
        p2 = rk4_map_with_tangent(_duffing(g), y, 0.0, period, steps, 2)[0]
        assert np.max(np.abs(p2 - y)) < 1e-10
        amp.append(np.max(np.abs(p1 - y)))
    amp = np.array(amp)
    assert np.all(amp > 1e-3)  # not the period-1 orbit again
    near = dp < 1e-3
    assert near.sum() >= 3
    ratio = amp[near] ** 2 / dp[near]
    assert np.ptp(ratio) < 0.01 * ratio.mean()
    assert b2.stable[1:4].all()
    pd2 = [b for b in b2.bifurcations if b["kind"] == "period-doubling"]
    assert len(pd2) == 1 and g1 < pd2[0]["parameter"] < 0.3
    b4 = an.switch_branch(_duffing, pd2[0], stop=0.3, period=period, n=2, steps=steps,
                          parameter="g", max_points=6)  # fmt: skip
    y, g = b4.points[2], b4.parameter[2]
    p2 = rk4_map_with_tangent(_duffing(g), y, 0.0, period, steps, 2)[0]
    p4 = rk4_map_with_tangent(_duffing(g), y, 0.0, period, steps, 4)[0]
    assert np.max(np.abs(p4 - y)) < 1e-10 and np.max(np.abs(p2 - y)) > 1e-4
    with pytest.raises(ValueError, match="period doubling"):
        an.switch_branch(_duffing, {"kind": "fold", "parameter": 0.2, "point": [0, 0]},
                         stop=0.3, period=period)  # fmt: skip


def test_branch_switching_on_the_half_car_at_a_period_doubling_of_high_humps():
    """At 44 km/h the period-1 orbit period-doubles on 112 mm humps. The switched branch is
    made of true period-2 orbits (P^2(y) = y, P(y) != y), born stable (supercritical), whose
    split grows like the square root of the distance to the doubling."""
    from ridechaos.analysis._halfcar_orbits import HalfCarMap

    v = rc.kmh_to_ms(44.0)
    br = an.continue_halfcar("hump-height", 0.10, 0.12, speed=v)
    pd = [b for b in br.bifurcations if b["kind"] == "period-doubling"]
    assert len(pd) == 1 and 0.111 < pd[0]["parameter"] < 0.113
    assert pd[0]["criticality"] == "supercritical", pd[0]
    two = an.switch_halfcar_branch("hump-height", pd[0], 0.12, speed=v)
    assert two.reached and np.all(two.stable[1:6])
    split = []
    for h, y in zip(two.parameter[1:8], two.points[1:8], strict=True):
        road = rc.HumpField(h=float(h))
        p1 = HalfCarMap(road=road).evaluate_batch(y, [v])[0][0]
        p2 = HalfCarMap(road=road, n=2).evaluate_batch(y, [v])[0][0]
        assert np.max(np.abs(p2 - y)) < 1e-10
        split.append(np.linalg.norm(p1 - y))
    split = np.array(split)
    assert split.min() > 1e-3
    ratio = split[1:] ** 2 / (two.parameter[2:8] - pd[0]["parameter"])
    assert ratio.max() / ratio.min() < 1.2, ratio
    with pytest.raises(ValueError, match="period doubling"):
        an.switch_halfcar_branch("hump-height", {"kind": "torus", "parameter": 0.1}, 0.12, speed=v)


@pytest.mark.slow  # 20-40 s on two cores (no mutant needs it): the slow stage of .ci/run
def test_two_parameter_continuation_follows_mathieus_b1_curve_to_its_small_q_series():
    """The period doubling b_1(q) of the Mathieu equation, located at q = 1 (-0.1102488170),
    followed in (a, q) down to q = 0.01, where b_1 = 1 - q - q^2/8 + q^3/64 - q^4/1536 + ...
    (DLMF 28.6.2), and up to q = 3, where a one-parameter continuation in a at that q locates
    the same point (a different route: detection and regula falsi on a branch)."""
    br = an.continue_orbit(_mathieu, [0.0, 0.0], parameter="a", start=-1.0, stop=1.0,
                           period=np.pi, steps=256)  # fmt: skip
    b1 = next(b for b in br.bifurcations if b["kind"] == "period-doubling")
    down = an.continue_bifurcation(_mathieu, b1, start=1.0, stop=0.01, period=np.pi, steps=256,
                                   names=("a", "q"))  # fmt: skip
    assert down.reached and down.q[-1] == pytest.approx(0.01, abs=1e-12)
    q = 0.01
    assert down.p[-1] == pytest.approx(1 - q - q**2 / 8 + q**3 / 64 - q**4 / 1536, abs=1e-7)
    assert np.all(np.diff(down.q) < 0) and np.all(np.diff(down.p) > 0)
    up = an.continue_bifurcation(_mathieu, b1, start=1.0, stop=3.0, period=np.pi, steps=256,
                                 names=("a", "q"))  # fmt: skip
    assert up.reached and np.all(up.residual < 1e-10)
    at3 = an.continue_orbit(lambda a: _mathieu(a, 3.0), [0.0, 0.0], parameter="a",
                            start=up.p[-1] - 0.5, stop=up.p[-1] + 0.5, period=np.pi, steps=256)
    pd3 = [b["parameter"] for b in at3.bifurcations if b["kind"] == "period-doubling"]
    assert min(abs(p - up.p[-1]) for p in pd3) < 1e-9
    for mu in up.multipliers:  # a multiplier on -1 all along
        assert np.min(np.abs(mu + 1)) < 1e-6


def test_two_parameter_continuation_of_a_period_doubling_of_the_forced_duffing_oscillator():
    """The Duffing period doubling at g = 0.2656 (omega = 1.2) followed in (g, omega) to
    omega = 1.3 (the period T = 2 pi / omega moves with it): a one-parameter continuation in g
    at omega = 1.3 locates it at the same g to 1e-9."""
    period = 2 * np.pi / 1.2
    o = an.periodic_orbit(_duffing(0.2), [1.0, 0.0], period=period, steps=128)
    br = an.continue_orbit(_duffing, o.point, parameter="g", start=0.2, stop=0.3, period=period,
                           steps=128)  # fmt: skip
    pd = next(b for b in br.bifurcations if b["kind"] == "period-doubling")
    cur = an.continue_bifurcation(_duffing, pd, start=1.2, stop=1.3,
                                  period=lambda g, w: 2 * np.pi / w, steps=128, names=("g", "w"))
    assert cur.reached and cur.q[-1] == pytest.approx(1.3, abs=1e-12)
    g_end = cur.p[-1]
    assert 0.27 < g_end < 0.35
    o2 = an.periodic_orbit(_duffing(g_end - 0.02, 1.3), cur.points[-1], period=2 * np.pi / 1.3,
                           steps=128)  # fmt: skip
    at = an.continue_orbit(lambda g: _duffing(g, 1.3), o2.point, parameter="g",
                           start=g_end - 0.02, stop=g_end + 0.02, period=2 * np.pi / 1.3,
                           steps=128)  # fmt: skip
    pds = [b["parameter"] for b in at.bifurcations if b["kind"] == "period-doubling"]
    assert len(pds) == 1 and abs(pds[0] - g_end) < 1e-9
    with pytest.raises(ValueError, match="kind must be"):
        an.continue_bifurcation(_duffing, {"kind": "grazing", "parameter": 0.2, "point": [0, 0]},
                                start=1.2, stop=1.3, period=1.0)  # fmt: skip


def test_half_car_torus_followed_in_speed_and_hump_height_meets_the_per_speed_boundary():
    """The torus of the half car at 29.5 km/h / 43.7 mm followed in (hump height, speed) down
    to 28 km/h: along the curve the critical pair stays on the unit circle, and at a speed on
    it the one-parameter continuation in hump height (the map's boundary) loses stability at
    the same height."""
    from ridechaos.analysis._halfcar_orbits import continue_halfcar_bifurcation

    v0 = rc.kmh_to_ms(29.5)
    br = an.continue_halfcar("hump-height", 0.03, 0.06, speed=v0)
    torus = next(b for b in br.bifurcations if b["kind"] == "torus")
    cur = continue_halfcar_bifurcation(torus, v0, rc.kmh_to_ms(28.0))
    assert cur.reached and len(cur.q) >= 5
    for mu in cur.multipliers:
        pair = mu[mu.imag > 1e-9]
        assert np.min(np.abs(np.abs(pair) - 1)) < 1e-8
    i = len(cur.q) // 2
    sb = an.stability_boundary([cur.q[i]], "hump-height", 0.03, 0.07)
    assert str(sb["loss_kind"].values[0]) == "torus"
    assert float(sb["loss_value"].values[0]) == pytest.approx(cur.p[i], rel=1e-6)
    assert np.all(np.diff(cur.q) < 0) and cur.p[-1] > cur.p[0]  # higher humps needed lower down


def test_a_parameter_outside_its_domain_is_a_failed_step_not_an_error():
    """A continuation step that lands on a negative hump height (or speed) is rejected like a
    failed corrector (NaN), so the continuation halves its step instead of raising."""
    from ridechaos.analysis._halfcar_orbits import _halfcar_evaluators

    ev, events = _halfcar_evaluators("hump-height", rc.Vehicle(), rc.HumpField(), rc.Numerics(),
                                     rc.kmh_to_ms(28.0), 1)  # fmt: skip
    py, m, tr = ev(np.zeros(8), -0.01)
    assert np.all(np.isnan(py)) and np.all(np.isnan(m)) and events(np.zeros(8), -0.01) == ()
    assert np.all(np.isfinite(ev(np.zeros(8), 0.01)[0]))
    ev_v, _ = _halfcar_evaluators("speed", rc.Vehicle(), rc.HumpField(), rc.Numerics(), None, 1)
    assert np.all(np.isnan(ev_v(np.zeros(8), -1.0)[0]))
