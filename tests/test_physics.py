"""The equations and the road, checked against an oracle that shares no code with the kernels.

``oracle.py`` restates ``docs/model.md`` in plain NumPy. Here it is compared with the kernels'
right-hand side at random states that visit every regime (lifted and compressed tyres, both
damper directions, large pitch, every force law, non-default geometry, active forces), and its
integration by scipy on a road whose period is not 1 m, with a finite field and a shifted start,
is compared with the kernels' sections and histories.
"""

import math

import numpy as np
import oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import ridechaos as rc
from ridechaos import analysis, comfort
from ridechaos.integrate import modes
from ridechaos.integrate._api import _pack_vehicles
from ridechaos.integrate._reference import _rhs
from ridechaos.model._equations import forces_along

N_STATES = 10_000


def _kernel_rhs(vehicle, y, zf, zfd, zr, zrd, active=None):
    p, fast, act = _pack_vehicles(vehicle, 1, active)
    return _rhs(np.ascontiguousarray(p.T), fast, act, np.asarray(y, float), zf, zfd, zr, zrd)


def _random_vehicle(rng, law, general_exponents):
    scale = rng.uniform(0.6, 1.6, size=12)
    kw = dict(m_b=1180 * scale[0], J=633.615 * scale[1], m_f=50 * scale[2], m_r=45 * scale[3],
              l_f=1.123 * scale[4], l_r=1.377 * scale[5], k_f1=140000 * scale[6],
              k_r1=140000 * scale[7], k_f2=36952 * scale[8], k_r2=30130 * scale[9],
              c_f1=10 * scale[10], c_r1=100 * scale[11], c_f2u=rng.uniform(100, 2000),
              c_f2d=rng.uniform(100, 2000), c_r2u=rng.uniform(100, 2000),
              c_r2d=rng.uniform(100, 2000), g=rng.uniform(9.7, 9.9), force_law=law)  # fmt: skip
    if general_exponents:
        kw.update(n_f1=rng.uniform(1.0, 1.6), n_r1=rng.uniform(1.0, 1.6),
                  n_f2=rng.uniform(1.0, 2.0), n_r2=rng.uniform(1.0, 2.0))  # fmt: skip
    return rc.Vehicle(**kw)


def _random_state(rng, veh):
    """A state around equilibrium with tyres either lifted (extension beyond the static
    compression) or compressed, dampers either way, pitch up to 0.5 rad."""
    _, _, t_f, t_r = veh.static_compressions() if veh.force_law == "preloaded" else (0, 0, 0, 0)
    y = np.empty(8)
    y[0] = rng.uniform(-0.15, 0.15)
    y[1] = rng.uniform(-2.0, 2.0)
    y[2] = rng.uniform(-0.5, 0.5)
    y[3] = rng.uniform(-3.0, 3.0)
    y[4] = rng.uniform(-0.1, 0.1) + (t_f * rng.uniform(1.0, 3.0) if rng.random() < 0.3 else 0.0)
    y[5] = rng.uniform(-2.0, 2.0)
    y[6] = rng.uniform(-0.1, 0.1) + (t_r * rng.uniform(1.0, 3.0) if rng.random() < 0.3 else 0.0)
    y[7] = rng.uniform(-2.0, 2.0)
    road = rng.uniform(-0.05, 0.1, size=2), rng.uniform(-3.0, 3.0, size=2)
    return y, road


def _close(a, b, ref):
    """Relative agreement, with ``ref`` the scale below which an acceleration counts as zero
    (accelerations are sums of forces of order m g; their rounding is relative to that)."""
    return np.abs(a - b) <= 1e-12 * (np.abs(b) + ref)


REF = np.array([1.0, 9.81, 1.0, 1.0, 1.0, 9.81, 1.0, 9.81])


def test_kernel_rhs_equals_the_oracle_at_random_states():
    """10,000 states over every force law, both exponent paths, random geometry and active
    gains on a quarter of them; the regimes the states visit are counted, so the test cannot
    pass by only seeing the smooth, linear, compressed part."""
    rng = np.random.default_rng(20261214)
    seen = dict(lifted=0, compressed=0, rebound=0, compression=0, large_pitch=0, pull=0)
    laws = [(law, gen) for law in rc.FORCE_LAWS for gen in (False, True) if
            not (law == "linear" and gen)]  # fmt: skip
    n_each = N_STATES // len(laws) + 1
    checked = 0
    for law, gen in laws:
        for i in range(n_each):
            if i % 50 == 0:
                veh = _random_vehicle(rng, law, gen)
                p = veh.to_dict()
                active = None
                if i % 200 == 0:
                    active = rc.ActiveForces(rng.normal(0, 2000, size=(2, 8)))
            y, ((zf, zr), (zfd, zrd)) = _random_state(rng, veh)
            gains = None if active is None else active.gains
            want = oracle.rhs(p, y, zf, zfd, zr, zrd, gains)
            got = _kernel_rhs(veh, y, zf, zfd, zr, zrd, active)
            ok = _close(got, want, REF)
            assert ok.all(), (law, gen, veh, y, zf, zfd, zr, zrd, got, want)
            checked += 1
            f_f, f_r, pf, pr = oracle.forces(p, y, zf, zfd, zr, zrd)
            if law == "preloaded":
                _, _, t_f, _ = oracle.static_compressions(p)
                seen["lifted"] += t_f - (y[4] - zf) <= 0
                seen["compressed"] += pf > 0
            else:
                seen["pull"] += pf < 0  # bilateral tyres pull when extended
            dd_f = y[1] - p["l_f"] * math.cos(y[2]) * y[3] - y[5]
            seen["rebound"] += dd_f > 0
            seen["compression"] += dd_f < 0
            seen["large_pitch"] += abs(y[2]) > 0.4
    assert checked >= N_STATES
    assert all(count > 200 for count in seen.values()), seen


def test_a_lifted_tyre_neither_pushes_nor_pulls():
    veh = rc.Vehicle()
    _, _, t_f, t_r = veh.static_compressions()
    y = np.zeros(8)
    y[4] = t_f + 0.01  # front wheel 1 cm above where its tyre would touch
    y[6] = -0.01  # rear tyre compressed 1 cm more than at rest
    out = np.empty((1, 6))
    p, fast, act = _pack_vehicles(veh, 1, None)
    forces_along(np.ascontiguousarray(p.T), fast, act, y[None, :], np.zeros(1), np.zeros(1),
                 np.zeros(1), np.zeros(1), out)  # fmt: skip
    assert out[0, 2] == 0.0
    w_r = veh.static_loads[1] + veh.m_r * veh.g
    assert out[0, 3] == pytest.approx(veh.k_r1 * (t_r + 0.01) ** 1.25)
    assert out[0, 3] > w_r
    # a tyre about to leave the road fast (damping beyond the spring): zero, not negative
    y = np.zeros(8)
    y[4] = 0.5 * t_f
    y[5] = 1e4
    forces_along(np.ascontiguousarray(p.T), fast, act, y[None, :], np.zeros(1), np.zeros(1),
                 np.zeros(1), np.zeros(1), out)  # fmt: skip
    assert out[0, 2] == 0.0


def test_damper_rate_depends_on_direction():
    """Rebound (extension, D' > 0) takes c_2u, compression c_2d: the force per unit rate."""
    veh = rc.Vehicle(c_f2u=800.0, c_f2d=200.0, c_r2u=700.0, c_r2d=300.0)
    p, fast, act = _pack_vehicles(veh, 1, None)
    out = np.empty((1, 6))
    for rate, c_f, c_r in ((0.3, 800.0, 700.0), (-0.3, 200.0, 300.0)):
        y = np.zeros(8)
        y[1] = rate  # body moves up at rest: both suspensions extend at `rate`
        forces_along(np.ascontiguousarray(p.T), fast, act, y[None, :], np.zeros(1), np.zeros(1),
                     np.zeros(1), np.zeros(1), out)  # fmt: skip
        w_f, w_r = veh.static_loads
        # suspension force in tension: -preload + c D'
        assert out[0, 0] == pytest.approx(-w_f + c_f * rate, rel=1e-12)
        assert out[0, 1] == pytest.approx(-w_r + c_r * rate, rel=1e-12)


def test_active_forces_against_a_hand_computation():
    veh = rc.Vehicle()
    gains = np.zeros((2, 8))
    gains[0, 1] = 1500.0  # front: skyhook on the body's heave rate
    gains[1, 4] = -2.0e4  # rear: on the front wheel's height
    y = np.array([0.01, 0.2, 0.003, -0.1, -0.004, 0.3, 0.002, -0.2])
    with_u = _kernel_rhs(veh, y, 0.0, 0.0, 0.0, 0.0, rc.ActiveForces(gains))
    without = _kernel_rhs(veh, y, 0.0, 0.0, 0.0, 0.0)
    u_f = -1500.0 * 0.2
    u_r = 2.0e4 * -0.004
    d = with_u - without
    assert d[1] == pytest.approx(-(u_f + u_r) / veh.m_b, rel=1e-9)
    assert d[3] == pytest.approx(math.cos(y[2]) * (veh.l_f * u_f - veh.l_r * u_r) / veh.J, rel=1e-9)
    assert d[5] == pytest.approx(u_f / veh.m_f, rel=1e-9)
    assert d[7] == pytest.approx(u_r / veh.m_r, rel=1e-9)
    assert d[0] == d[2] == d[4] == d[6] == 0.0


# -- the road and the integrators against an independent integration -------------------------

ROAD = dict(h=0.03, S1=0.7, S2=0.45, a=0.12, n_humps=6, start=-0.8)  # L_p = 1.15 m


def _oracle_solve(veh, road_kw, speed, t_eval, gains=None, y0=None):
    """The oracle's equations with scipy's DOP853, cut where either axle meets a corner."""
    p = veh.to_dict()
    wb = p["l_f"] + p["l_r"]
    h, S1, S2, a, nh, s0 = (road_kw[k] for k in ("h", "S1", "S2", "a", "n_humps", "start"))
    t_end = float(np.max(t_eval))
    s_end = s0 + speed * t_end
    cut = [(c - s0) / speed for c in oracle.corners(h, S1, S2, a, s0, s_end, nh)]
    cut += [(c + wb - s0) / speed for c in oracle.corners(h, S1, S2, a, s0 - wb, s_end - wb, nh)]
    knots = np.unique(np.concatenate([[0.0], cut, t_eval]))
    y = np.zeros(8) if y0 is None else np.array(y0, float)
    out = {0.0: y.copy()}
    for ta, tb in zip(knots[:-1], knots[1:], strict=True):
        sm = s0 + speed * 0.5 * (ta + tb)
        # the piece the interval lies on, for each axle (its slope is constant there)
        _, slope_f = oracle.trapezoid(sm, h, S1, S2, a, nh)
        _, slope_r = oracle.trapezoid(sm - wb, h, S1, S2, a, nh)
        zfa, _ = oracle.trapezoid(s0 + speed * ta, h, S1, S2, a, nh)
        zra, _ = oracle.trapezoid(s0 + speed * ta - wb, h, S1, S2, a, nh)

        def f(t, yy, ta=ta, zfa=zfa, zra=zra, slope_f=slope_f, slope_r=slope_r):
            ds = speed * (t - ta)
            return oracle.rhs(p, yy, zfa + slope_f * ds, slope_f * speed, zra + slope_r * ds,
                              slope_r * speed, gains)  # fmt: skip

        sol = solve_ivp(f, (ta, tb), y, method="DOP853", rtol=1e-11, atol=1e-13)
        y = sol.y[:, -1]
        out[tb] = y.copy()
    return np.array([out[t] for t in t_eval])


@pytest.mark.parametrize("law", rc.FORCE_LAWS)
def test_strobe_kernel_follows_the_oracle_on_a_finite_shifted_field(law):
    """Period 1.15 m, ramps 0.12 m, six humps, the front axle starting 0.8 m before the first:
    the rear axle's lag, the field's end, the start and the period all enter the answer. The
    run records past the end of the field (t up to 3.6 s, the field ends after ~1.3 s)."""
    veh = rc.Vehicle(force_law=law)
    road = rc.HumpField(**ROAD)
    speed = rc.kmh_to_ms(23.0)
    num = rc.Numerics(steps_per_period=512, transient=0.3, periods=25)
    ds = rc.strobe_sweep([speed], veh, road, num)
    assert ds["status"].values[0] == 0
    want = _oracle_solve(veh, ROAD, speed, ds["section_time"].values[0])
    got = ds["section"].values[0]
    scale = np.max(np.abs(want), axis=0)
    assert np.all(scale[[0, 2, 4, 6]] > 1e-3 * np.array([1, 0.1, 1, 1]))  # it moved
    np.testing.assert_array_less(np.max(np.abs(got - want), axis=0), 2e-4 * scale + 1e-12)


def test_history_and_pass_follow_the_oracle_with_active_forces():
    """The history path (used by comfort and plots) on the same road, with active forces on,
    and the variable-speed kernel at a constant-speed profile."""
    veh = rc.Vehicle()
    gains = np.zeros((2, 8))
    gains[0, 1], gains[1, 1] = 800.0, 800.0
    road = rc.HumpField(**ROAD)
    speed = rc.kmh_to_ms(31.0)
    num = rc.Numerics(steps_per_period=512, transient=1.0, periods=10)
    hist = rc.simulate_history(speed, veh, road, num, active=rc.ActiveForces(gains), decimate=64)
    assert hist.attrs["status"] == "ok"
    t = hist["time"].values[1:]
    want = _oracle_solve(veh, ROAD, speed, t, gains)
    got = hist["state"].values[1:]
    scale = np.max(np.abs(want), axis=0)
    np.testing.assert_array_less(np.max(np.abs(got - want), axis=0), 2e-4 * scale + 1e-12)
    # without the active forces the answer is clearly different
    passive = _oracle_solve(veh, ROAD, speed, t[-5:])
    assert np.max(np.abs(passive[:, 0] - got[-5:, 0])) > 1e-2 * scale[0]


def test_rear_wheel_meets_the_road_one_wheelbase_later():
    """Two identical wheels on (almost) no suspension: each is a tyre oscillator driven by its
    own road, so the rear wheel's motion must be the front wheel's delayed by (l_f + l_r) / v.
    A single hump, the front axle starting 1 m before it; the delay is 512 steps exactly."""
    veh = rc.Vehicle(force_law="linear", m_r=50.0, k_f2=1e-6, k_r2=1e-6, c_f2u=0.0, c_f2d=0.0,
                     c_r2u=0.0, c_r2d=0.0, c_r1=10.0)  # fmt: skip
    road = rc.HumpField(h=0.01, S1=0.5, S2=19.5, n_humps=1, start=-1.0)
    speed = 5.0  # L_p / v = 4 s, 4096 steps per period: dt = 1/1024 s; delay 0.5 s
    num = rc.Numerics(steps_per_period=4096, transient=0.0, periods=1)
    hist = rc.simulate_history(speed, veh, road, num, duration=2.0)
    xf = hist["state"].sel(variable="x_f").values
    xr = hist["state"].sel(variable="x_r").values
    lag = 512
    assert np.max(np.abs(xf)) > 1e-3
    assert np.max(np.abs(xr[:lag])) < 1e-12  # nothing reaches the rear before its delay
    np.testing.assert_allclose(xr[lag:], xf[:-lag], rtol=0, atol=1e-7 * np.max(np.abs(xf)))


# -- the Lyapunov time base on a road whose period is not 1 m --------------------------------

def test_exponent_on_a_periodic_orbit_is_the_slowest_decay_rate_whatever_the_period():
    """On a stable period-1 orbit of nearly linear motion the largest exponent is the slowest
    mode's decay rate -zeta omega (1/s). With L_p = 2 m and 0.6 m, a time base of 1/v instead of
    L_p/v would be off by a factor 2 or 0.6."""
    veh = rc.Vehicle()
    rate = min(m["damping_ratio"] * 2 * np.pi * m["frequency_hz"] for m in modes(veh))
    num = rc.Numerics(transient=60.0, periods=500, steps_per_period=64)
    for s1, s2, kmh in ((0.5, 1.5, [70.0, 90.0]), (0.4, 0.2, [25.0, 35.0])):
        road = rc.HumpField(h=0.005, S1=s1, S2=s2)  # records of 30-50 s
        ds = analysis.constant_sweep(rc.kmh_to_ms(np.array(kmh)), veh, road, num)
        assert list(ds["motion_class"].values) == ["period-1", "period-1"]
        np.testing.assert_allclose(ds["lle"].values, -rate, rtol=0.15)


# -- lift-off in the nonlinear regime ---------------------------------------------------------

def test_big_humps_lift_the_wheels_and_the_contact_force_stays_unilateral():
    """Where the docs say the wheels fly (90 mm humps near the wheel hop) the steady run has the
    tyres off the road part of the time; along the whole run the contact force is never negative
    and is zero whenever the tyre is not compressed."""
    veh = rc.Vehicle()
    road = rc.HumpField(h=0.06)
    speed = rc.kmh_to_ms(29.5)
    num = rc.Numerics(transient=3.0, periods=30)
    m = comfort.ride_measures(speed, veh, road, num)
    assert m["status"] == "ok"
    assert min(m["lift_off_fraction"]) > 0.05
    small = comfort.ride_measures(speed, veh, rc.HumpField(h=0.005), num)
    assert max(small["lift_off_fraction"]) == 0.0
    hist = rc.simulate_history(speed, veh, road, num, decimate=4)
    y = hist["state"].values
    s = hist["position"].values
    zf = road.height(s)
    zr = road.height(s - veh.wheelbase)
    p, fast, act = _pack_vehicles(veh, 1, None)
    out = np.empty((s.size, 6))
    zero = np.zeros(s.size)
    forces_along(np.ascontiguousarray(p.T), fast, act, np.ascontiguousarray(y), zf, zero, zr,
                 zero, out)  # fmt: skip
    _, _, t_f, t_r = veh.static_compressions()
    assert np.all(out[:, 2:4] >= 0.0)
    lifted_f = t_f - (y[:, 4] - zf) <= 0
    assert lifted_f.any() and np.all(out[lifted_f, 2] == 0.0)


# -- divergence by each limit -----------------------------------------------------------------

@pytest.mark.parametrize("index, value, expect", [
    (0, 0.95, "ok"), (0, 1.05, "diverged"),      # body heave beyond 1 m
    (2, 0.45, "ok"), (2, 0.55, "diverged"),      # pitch beyond 0.5 rad
    (4, -0.95, "ok"), (4, -1.05, "diverged"),    # front wheel
    (6, 0.95, "ok"), (6, 1.05, "diverged"),      # rear wheel
    (1, 1e308, "diverged"),                      # overflows to inf, then NaN
])  # fmt: skip
def test_divergence_by_each_limit(index, value, expect):
    """The limits are checked on the state after every step; a start just inside a limit,
    with a body that cannot move far in a millisecond, is still ok after it."""
    y0 = np.zeros(8)
    y0[index] = value
    veh = rc.Vehicle(force_law="linear", k_f1=1.0, k_r1=1.0, k_f2=1.0, k_r2=1.0)
    num = rc.Numerics(steps_per_period=16, transient=0.0, periods=2)  # samples y(0), y(T)
    ds = rc.strobe_sweep([50.0], veh, rc.HumpField(h=0.0), num, y0=y0)
    status = "ok" if ds["status"].values[0] == 0 else "diverged"
    assert status == expect
    if expect == "diverged":  # the sample after the first period is NaN
        assert np.all(np.isnan(ds["section"].values[0, -1]))


@pytest.mark.parametrize("index, value, expect", [
    (0, 0.25, "ok"), (0, 0.35, "diverged"), (2, 0.25, "ok"), (2, 0.35, "diverged"),
    (4, -0.25, "ok"), (6, 0.35, "diverged"),
])  # fmt: skip
def test_the_physical_range_is_the_vehicles(index, value, expect):
    """The limits are values of the vehicle (here 0.3 m and 0.3 rad), in both kernels, and the
    explanation names the quantity against the vehicle's own limit."""
    from ridechaos.integrate._roads import explain_divergence

    y0 = np.zeros(8)
    y0[index] = value
    veh = rc.Vehicle(force_law="linear", k_f1=1.0, k_r1=1.0, k_f2=1.0, k_r2=1.0, x_max=0.3,
                     theta_max=0.3)  # fmt: skip
    num = rc.Numerics(steps_per_period=16, transient=0.0, periods=2)
    ds = rc.strobe_sweep([50.0], veh, rc.HumpField(h=0.0), num, y0=y0)
    assert ("ok" if ds["status"].values[0] == 0 else "diverged") == expect
    hist = rc.simulate_history(50.0, veh, rc.HumpField(h=0.0), num, y0=y0)
    assert hist.attrs["status"] == expect
    if expect == "diverged":
        y = np.array([y0, np.full(8, np.nan)])
        assert "0.3" in explain_divergence(np.array([0.0, 0.01]), y, veh)
    with pytest.raises(ValueError, match="theta_max"):
        rc.Vehicle(theta_max=0.6)
    with pytest.raises(ValueError, match="x_max"):
        rc.Vehicle(x_max=0.0)


# -- two code paths, over random configurations ----------------------------------------------

@settings(max_examples=12, deadline=None)
@given(h=st.floats(0.002, 0.03), s1=st.floats(0.3, 1.0), s2=st.floats(0.1, 1.5),
       ramp=st.floats(0.05, 0.5), law=st.sampled_from(rc.FORCE_LAWS),
       n=st.sampled_from([256, 384, 512]), kmh=st.floats(20.0, 90.0),
       n_humps=st.sampled_from([None, 3, 40]), start=st.floats(-1.0, 1.0))  # fmt: skip
def test_strobe_sections_equal_history_sections(h, s1, s2, ramp, law, n, kmh, n_humps, start):
    """The constant-speed kernel (a road table of one period) and the history kernel (the road
    evaluated piece by piece) share no road code; their sections must agree, and the run must
    be ok, not merely finite."""
    veh = rc.Vehicle(force_law=law)
    road = rc.HumpField(h=h, S1=s1, S2=s2, a=ramp * s1, n_humps=n_humps, start=start)
    num = rc.Numerics(steps_per_period=n, transient=0.5, periods=6)
    v = rc.kmh_to_ms(kmh)
    sec = rc.strobe_sweep([v], veh, road, num)
    hist = rc.simulate_history(v, veh, road, num)
    assert sec["status"].values[0] == 0 and hist.attrs["status"] == "ok"
    times = sec["section_time"].values[0]
    idx = np.searchsorted(hist["time"].values, times - 1e-9)
    np.testing.assert_allclose(hist["time"].values[idx], times, rtol=0, atol=1e-9)
    got = hist["state"].values[idx]
    scale = np.max(np.abs(got), axis=0) + 1e-9
    # the same step length, split at the corners by different code (a table of one period;
    # root finding along the road, which restarts the grid at a corner): two 4th-order
    # schemes, whose difference shrinks like N**-4 (measured 1e-6 at N = 64, 4e-9 at 256)
    err = np.max(np.abs(got - sec["section"].values[0]), axis=0)
    np.testing.assert_array_less(err, 1e-5 * scale + 1e-12)
