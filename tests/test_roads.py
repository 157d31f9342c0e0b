"""Roads as data: hump shapes, ISO 8608 random roads, enveloping filters, and the kernels on
profile roads against the independent oracle."""

from __future__ import annotations

import math

import numpy as np
import oracle
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import welch

import ridechaos as rc
from ridechaos import road as R
from ridechaos.integrate._roads import road_runs

# -- hump shapes ------------------------------------------------------------------------------


@pytest.mark.parametrize("shape, height, length, want", [
    ("circular", 0.075, 3.7, lambda h, L: 8 * h / (L * L + 4 * h * h)),  # exact: 1 / R
    ("cosine", 0.075, 3.7, lambda h, L: 2 * math.pi**2 * h / L**2),
    ("parabolic", 0.05, 2.0, lambda h, L: 8 * h / L**2),
])  # fmt: skip
def test_hump_peak_curvature_is_the_analytic_one(shape, height, length, want):
    s, z = R.hump_shape(shape, height, length, dx=0.001)
    prof = R.RoadProfile(s, z)
    _, kappa = prof.curvature()
    crest = np.argmax(z) - 1  # curvature() is at the inner knots
    assert -kappa[crest] == pytest.approx(want(height, length), rel=1e-4)
    assert z.max() == pytest.approx(height, abs=1e-7)
    assert z[0] == z[-1] == 0.0


def test_circular_hump_curvature_is_8h_over_l2_to_first_order():
    h, L = 0.075, 3.7
    s, z = R.hump_shape("circular", h, L, dx=0.001)
    _, kappa = R.RoadProfile(s, z).curvature()
    rel = abs(-kappa[np.argmax(z) - 1] / (8 * h / L**2) - 1)
    assert rel < 4 * (h / L) ** 2 + 1e-4  # the second-order term is 4 H^2 / L^2


def test_hump_sequence_places_humps_start_to_start():
    road = R.humps("trapezoid", 0.05, 1.0, ramp=0.25, count=3, spacing=20.0, run_in=10.0)
    for k in range(3):
        base = 10.0 + 20.0 * k
        assert road.height(base + 0.5) == pytest.approx(0.05)
        assert road.height(base - 0.01) == 0.0
        assert road.height(base + 0.125) == pytest.approx(0.025)
    assert road.end == pytest.approx(10.0 + 40.0 + 1.0 + 30.0)


def test_presets_and_recipes_rebuild_the_same_road():
    for name in R.PRESETS:
        road = R.preset(name)
        again = R.make_road(**road.recipe)
        assert again.digest() == road.digest(), name
        assert road.z.max() == pytest.approx(R.PRESETS[name]["height"], rel=1e-6)


def test_parse_road_forms_and_refusals():
    assert R.parse_road("uk-round-top").name == "uk-round-top"
    r = R.parse_road("uk-round-top:count=3,spacing=40")
    assert r.recipe["count"] == 3 and r.recipe["spacing"] == 40
    assert R.parse_road("iso8608:D,length=100,seed=4").recipe["road_class"] == "D"
    assert R.parse_road("humps:shape=cosine,height=0.05,length=3").recipe["shape"] == "cosine"
    for bad in ("nosuch", "uk-round-top:colour=red", "iso8608:Z", "humps:shape=square"):
        with pytest.raises(ValueError):
            R.parse_road(bad)


def test_csv_profile_round_trip(tmp_path):
    f = tmp_path / "road.csv"
    f.write_text("s_m,z_m\n0,0\n1,0.01\n2,0\n# end\n")
    road = R.parse_road(str(f))
    assert road.height(0.5) == pytest.approx(0.005)
    assert road.recipe["kind"] == "csv" and len(road.recipe["sha256"]) == 64
    f.write_text("s_m,z_m\n0,0\n1,x\n")
    with pytest.raises(ValueError, match="line 3"):
        R.from_csv(str(f))
    f.write_text("0,0\n1,0\n1,0.1\n")
    with pytest.raises(ValueError, match="increase strictly"):
        R.from_csv(str(f))


# -- ISO 8608 ---------------------------------------------------------------------------------


@pytest.mark.parametrize("cls", ["A", "C", "E"])
def test_iso8608_rms_over_the_band_is_the_class_value(cls):
    road = R.iso8608(cls, length=2000.0, seed=3, run_in=0.0)
    g0 = 16e-6 * 4 ** "ABCDEFGH".index(cls)
    n1, n2 = 0.011, 2.83
    want = math.sqrt(g0 * 0.1**2 * (1 / n1 - 1 / n2))  # integral of G0 (n/n0)^-2 over the band
    assert np.std(road.z) == pytest.approx(want, rel=1e-3)


def test_iso8608_psd_has_slope_minus_2_and_the_class_level():
    road = R.iso8608("C", length=4000.0, seed=5, run_in=0.0, dx=0.05)
    f, pxx = welch(road.z, fs=1 / 0.05, nperseg=4096)
    band = (f > 0.05) & (f < 2.0)
    slope, icpt = np.polyfit(np.log(f[band]), np.log(pxx[band]), 1)
    assert slope == pytest.approx(-2.0, abs=0.1)
    assert math.exp(icpt + slope * math.log(0.1)) == pytest.approx(256e-6, rel=0.15)


def test_iso8608_same_seed_same_road_other_seed_other_road():
    a = R.iso8608("B", 300.0, seed=7)
    b = R.iso8608("B", 300.0, seed=7)
    c = R.iso8608("B", 300.0, seed=8)
    assert np.array_equal(a.z, b.z)
    assert not np.allclose(a.z, c.z)
    with pytest.raises(ValueError, match="A-H"):
        R.iso8608("J")


# -- enveloping -------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["average", "disc", "tandem"])
def test_a_plateau_keeps_its_height_through_the_envelope(kind):
    road = R.preset("flat-top-table")
    eff = R.envelope(road, kind)
    base = road.recipe["run_in"]
    ramp = R.PRESETS["flat-top-table"]["ramp"]
    mid = base + ramp + 3.5  # the middle of the 7 m plateau
    assert eff.height(mid) == pytest.approx(0.075, abs=1e-12)
    assert eff.height(base - 2.0) == pytest.approx(0.0, abs=1e-12)
    assert np.max(eff.z) <= 0.075 + 1e-12  # a filter does not raise the road


@pytest.mark.parametrize("wavelength", [0.5, 1.0, 3.0])
def test_moving_average_gain_is_the_sinc_of_the_wavelength_ratio(wavelength):
    s = np.linspace(0.0, 40.0, 40001)
    road = R.RoadProfile(s, 0.01 * np.sin(2 * np.pi * s / wavelength))
    length = 0.2
    eff = R.moving_average(road, length, dx=0.001)
    inner = (eff.s > 5) & (eff.s < 35)
    gain = np.max(np.abs(eff.z[inner])) / 0.01
    x = length / wavelength
    assert gain == pytest.approx(math.sin(math.pi * x) / (math.pi * x), rel=2e-4)


@pytest.mark.parametrize("h", [0.01, 0.05])
def test_a_rigid_disc_meets_a_step_sqrt_2rh_minus_h2_ahead(h):
    r = 0.3135
    road = R.RoadProfile([0.0, 10.0, 10.0 + 1e-9, 20.0], [0.0, 0.0, h, h])
    dx = 1e-4
    eff = R.rigid_disc(road, r, dx=dx)
    first = eff.s[np.argmax(eff.z > 1e-12)]
    assert 10.0 - first == pytest.approx(math.sqrt(2 * r * h - h * h), abs=2 * dx)
    assert eff.height(10.0 + r + 0.01) == pytest.approx(h, abs=1e-12)


def test_tandem_cam_bridges_a_short_bump_and_smooths_a_step():
    bar = R.humps("trapezoid", 0.02, 0.05, ramp=0.01, count=1, run_in=5.0, run_out=5.0)
    eff = R.tandem_cam(bar)
    assert 0 < eff.z.max() < 0.02  # a 5 cm bar is felt lower and longer
    wide = np.sum(eff.z > 1e-4) * (eff.s[1] - eff.s[0])
    assert wide > 0.05 + R.Tyre().contact_length * 0.5


# -- the kernels on profile roads ------------------------------------------------------------


def _oracle_over(veh, zfun, speed, t_eval, start=0.0):
    """The oracle's equations with DOP853 over a smooth road ``zfun(s) -> (z, dz/ds)``."""
    p = veh.to_dict()
    wb = p["l_f"] + p["l_r"]

    def f(t, y):
        s = start + speed * t
        zf, sf = zfun(s)
        zr, sr = zfun(s - wb)
        return oracle.rhs(p, y, zf, sf * speed, zr, sr * speed)

    sol = solve_ivp(f, (0.0, float(t_eval[-1])), np.zeros(8), method="DOP853", rtol=1e-10,
                    atol=1e-12, t_eval=t_eval, max_step=2e-3)  # fmt: skip
    return sol.y.T


def test_profile_road_run_follows_the_oracle_over_a_cosine_hump():
    """A 5 cm x 2 m cosine hump sampled every 2 mm: the kernel on the piecewise-linear profile
    against DOP853 on the exact cosine (the difference is the sampling's, ~1e-4 relative)."""
    veh = rc.Vehicle()
    h, L, base = 0.05, 2.0, 3.0
    road = R.humps("cosine", h, L, count=1, run_in=base, run_out=5.0, dx=0.002)

    def zfun(s):
        x = s - base
        if 0 <= x <= L:
            return (0.5 * h * (1 - math.cos(2 * math.pi * x / L)),
                    h * math.pi / L * math.sin(2 * math.pi * x / L))
        return 0.0, 0.0

    v = rc.kmh_to_ms(25.0)
    ds = road_runs(road, [v], veh, settle=0.5, record_rate=500.0)
    n = int(ds["n_samples"].values[0])
    t = ds["time"].values[0, :n]
    y = ds["state"].values[0, :n]
    want = _oracle_over(veh, zfun, v, t)
    scale = np.max(np.abs(want), axis=0)
    err = np.max(np.abs(y - want), axis=0) / scale
    assert np.all(err < 2e-3), err  # the oracle's rear axle is one wheelbase behind


def test_profile_knot_splitting_keeps_4th_order():
    """A piecewise-linear road (knots off the step grid): halving the step cuts the error by
    about 16."""
    veh = rc.Vehicle(c_f2d=500.0, c_r2d=500.0)  # no damper kink: the law is smooth
    road = R.humps("trapezoid", 0.02, 0.9, ramp=0.33, count=3, spacing=2.17, run_in=0.7,
                   run_out=1.0)  # fmt: skip
    v = rc.kmh_to_ms(20.0)
    errs = []
    finals = []
    for step in (4e-3, 2e-3, 1e-3, 2.5e-4):
        ds = road_runs(road, [v], veh, settle=0.3, max_step=step, record_rate=1 / 0.008)
        finals.append(ds["final_state"].values[0])
    ref = finals[-1]
    errs = [np.max(np.abs(f - ref)) for f in finals[:-1]]
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order > 3.5), (errs, order)


def _crest_road(radius, base, r0=2.0, r1=3.0, hold=2.0, dx=0.002):
    """A crest whose ``z''`` is ``-1 / radius`` over ``hold`` m, entered and left through
    linear changes of ``z''`` (0 -> +k over ``r0`` m, +k -> -1/radius over ``r1`` m; ``k`` such
    that the road is flat again at both ends): the vertical acceleration a follower needs
    changes slowly, so a tyre's own dynamics add no overshoot to it."""
    kc = 1.0 / radius
    k1 = kc * (r1 + hold) / (r0 + r1)
    half = r0 + r1 + hold / 2
    x = np.arange(0.0, 2 * half + dx / 2, dx)
    u = np.minimum(x, 2 * half - x)  # symmetric about the crest
    kappa = np.where(u < r0, k1 * u / r0,
                     np.where(u < r0 + r1, k1 - (k1 + kc) * (u - r0) / r1, -kc))
    slope = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * dx)])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * dx)])
    return R.RoadProfile(np.concatenate([[0.0], base + x, [base + x[-1] + 5.0]]),
                         np.concatenate([[0.0], z, [z[-1]]])), half  # fmt: skip


def test_point_follower_leaves_a_circular_crest_at_sqrt_g_rc():
    """A wheel on a stiff, critically damped tyre, hardly loaded by a feather-light body, over a
    crest of radius ``R_c = 20 m``: it stays on the road at 0.95 ``sqrt(g R_c)`` and leaves it
    at 1.05 ``sqrt(g R_c)``, on the crest."""
    radius, base = 20.0, 5.0
    road, half = _crest_road(radius, base)
    assert abs(road.z[-1]) < 1e-3  # flat again, at the start's level
    veh = rc.Vehicle(m_b=0.1, J=0.1, m_f=40.0, m_r=40.0, k_f1=1e7, k_r1=1e7, n_f1=1.0,
                     n_r1=1.0, k_f2=50.0, k_r2=50.0, n_f2=1.0, n_r2=1.0, c_f1=4e4, c_r1=4e4,
                     c_f2u=1.0, c_f2d=1.0, c_r2u=1.0, c_r2d=1.0)  # fmt: skip
    v_crit = math.sqrt(veh.g * radius)
    ds = road_runs(road, [0.95 * v_crit, 1.05 * v_crit], veh, settle=0.2, max_step=1e-4,
                   record_rate=2000.0)  # fmt: skip
    static = (veh.m_f * veh.g + veh.static_loads[0]) / veh.k_f1
    lifted = []
    for j in range(2):
        n = int(ds["n_samples"].values[j])
        y = ds["state"].values[j, :n]
        s = ds["position"].values[j, :n]
        gap = y[:, 4] - road.height(s) - static  # > 0: the front tyre is off the road
        off = gap > 1e-6
        lifted.append(bool(np.any(off)))
        if np.any(off):  # where it leaves: where z'' turns convex, not before
            assert base + 2.0 <= s[off][0] <= base + 2 * half
    assert lifted == [False, True]


def test_opencrg_profile_reads_the_wheel_track(tmp_path):
    """A CRG file written with the reader's own writer: a 50 mm plateau under v = 0.8 m only;
    the track at v = 0.8 m sees it, the centre line does not."""
    pycrg = pytest.importorskip("pycrg")
    u = np.arange(0.0, 20.0, 0.01)
    v = np.array([-1.0, 0.0, 0.8, 1.0])
    z = np.zeros((u.size, v.size))
    z[(u > 5) & (u < 6), 2] = 0.05
    path = tmp_path / "bump.crg"
    pycrg.write(str(path), z, 0.01, v)
    track = R.parse_road(f"{path}:v=0.8")
    assert track.height(5.5) == pytest.approx(0.05, abs=1e-9)
    assert track.height(4.0) == pytest.approx(0.0, abs=1e-9)
    centre = R.from_crg(str(path), v=0.0)
    assert np.max(np.abs(centre.z)) < 1e-9
    assert R.make_road(**track.recipe).digest() == track.digest()
    with pytest.raises(ValueError, match="outside"):
        R.from_crg(str(path), v=2.0)


# -- periodic roads of any shape ---------------------------------------------------------------


def _paper_as_periodic(**kw):
    f = rc.HumpField(**kw) if kw else rc.HumpField()
    s = [0.0, f.a, f.S1 - f.a, f.S1, f.period]
    z = [0.0, f.h, f.h, 0.0, 0.0]
    return f, R.PeriodicRoad(s, z, f.n_humps, f.start)


@pytest.mark.parametrize("kw", [{}, dict(h=0.03, S1=0.7, S2=0.45, a=0.12, n_humps=6, start=-0.8)])
def test_a_periodic_profile_of_the_paper_trapezoid_is_the_hump_field(kw):
    """The same road told two ways: the constant-speed kernels agree to rounding; the history
    paths to 1e-8 (the profile has one more corner, at the end of a finite field, where a step
    is split on flat road: a truncation-level difference)."""
    field, periodic = _paper_as_periodic(**kw)
    num = rc.Numerics(steps_per_period=256, transient=2.0, periods=12)
    v = rc.kmh_to_ms(np.array([23.0, 54.2]))
    a = rc.strobe_sweep(v, rc.Vehicle(), field, num)["section"].values
    b = rc.strobe_sweep(v, rc.Vehicle(), periodic, num)["section"].values
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.nanmax(np.abs(a)))
    ha = rc.simulate_history(float(v[0]), rc.Vehicle(), field, num)
    hb = rc.simulate_history(float(v[0]), rc.Vehicle(), periodic, num)
    np.testing.assert_allclose(hb["state"].values, ha["state"].values, rtol=0,
                               atol=1e-8 * np.max(np.abs(ha["state"].values)))  # fmt: skip
    np.testing.assert_allclose(hb["section_time"].values, ha["section_time"].values, rtol=1e-13)


def test_periodic_uk_humps_run_through_the_constant_speed_machinery():
    road = R.periodic_preset("uk-round-top", spacing=20.0)
    assert road.period == 20.0 and road.h == pytest.approx(0.075)
    num = rc.Numerics(transient=120.0, periods=8)
    ds = rc.strobe_sweep([rc.kmh_to_ms(30.0)], rc.Vehicle(), road, num)
    sec = ds["section"].values[0]
    assert int(ds["status"].values[0]) == 0
    # a hump every 2.4 s; after 120 s (25 body decay times) the response is period-1
    np.testing.assert_allclose(sec[1:], sec[:-1], rtol=0, atol=1e-10)
    taller = road.replace(h=0.1)
    assert taller.h == pytest.approx(0.1) and taller.period == road.period
    with pytest.raises(ValueError, match="cannot change"):
        road.replace(S1=2.0)
    with pytest.raises(ValueError, match="no period"):
        R._periodic.parse_periodic("iso8608:C")
