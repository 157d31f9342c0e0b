"""Analysis on systems with known answers, and the half car's classifier."""

import numpy as np
import pytest

import ridechaos as rc
from ridechaos import analysis as an

SIGMA, RHO, BETA = 10.0, 28.0, 8.0 / 3.0


def lorenz(t, y):
    x, yy, z = y
    return np.array([SIGMA * (yy - x), x * (RHO - z) - yy, x * yy - BETA * z])


def lorenz_jac(t, y):
    x, yy, z = y
    return np.array([[-SIGMA, SIGMA, 0.0], [RHO - z, -1.0, -x], [yy, x, -BETA]])


def test_logistic_map_at_r4_has_exponent_ln2():
    sys = an.map(lambda x: 4.0 * x * (1.0 - x), jac=lambda x: 4.0 * (1.0 - 2.0 * x))
    lam = an.largest_lyapunov(sys, [0.3], transient=100, total=50_000)
    assert lam == pytest.approx(np.log(2.0), abs=0.01)


@pytest.mark.slow  # 12-23 s; in the slow stage to keep the default suite near 5 minutes
def test_lorenz_spectrum():
    sys = an.ode(lorenz, jac=lorenz_jac)
    lam = an.lyapunov_spectrum(sys, [1.0, 1.0, 1.0], dt=0.01, transient=20.0, total=400.0)
    assert lam[0] == pytest.approx(0.906, abs=0.05)
    assert abs(lam[1]) < 0.05
    assert lam.sum() == pytest.approx(-(SIGMA + 1 + BETA), abs=1e-3)
    assert np.all(np.diff(lam) < 0)


def test_lorenz_with_finite_difference_jacobian():
    sys = an.ode(lorenz)  # no Jacobian: central differences
    lam = an.lyapunov_spectrum(sys, [1.0, 1.0, 1.0], dt=0.01, transient=5.0, total=40.0)
    assert lam.sum() == pytest.approx(-(SIGMA + 1 + BETA), abs=1e-3)
    assert lam[0] > 0.5


def _forced_oscillator(zeta=0.05, omega=2 * np.pi, forcing=2 * np.pi * 1.7):
    def f(t, y):
        return np.array([y[1], -2 * zeta * omega * y[1] - omega**2 * y[0] + np.cos(forcing * t)])

    return an.ode(f, jac=lambda t, y: np.array([[0.0, 1.0], [-(omega**2), -2 * zeta * omega]]))


def test_stroboscopic_map_is_a_map_with_known_exponents():
    zeta, omega, forcing = 0.05, 2 * np.pi, 2 * np.pi * 1.7
    period = 2 * np.pi / forcing
    strobe = an.stroboscopic(_forced_oscillator(zeta, omega, forcing), period, steps=64)
    lam = an.lyapunov_spectrum(strobe, [0.0, 0.0], total=200)
    np.testing.assert_allclose(lam, [-zeta * omega * period] * 2, rtol=1e-5)  # RK4 error


def test_damped_forced_oscillator_is_period_1_with_one_spectral_line():
    forcing_hz = 1.7
    sys = _forced_oscillator(forcing=2 * np.pi * forcing_hz)
    period = 1 / forcing_hz
    strobe = an.stroboscopic(sys, period, steps=64)
    y = np.zeros(2)
    for _ in range(200):  # transient: 200 periods, decay exp(-0.31 * 118 s)
        y = strobe.step(y)
    samples = []
    for _ in range(60):
        y = strobe.step(y)
        samples.append(y)
    assert an.return_period(np.array(samples) / 1e-3, tol=1e-6, n_max=12) == 1
    # its time history has one line, at the forcing frequency
    n_per = 64
    x = [y[0]]
    t = 0.0
    for _ in range(40 * n_per):
        y = an.rk4_flow(sys, t, y, t + period / n_per, 1)
        t += period / n_per
        x.append(y[0])
    f, psd = an.power_spectrum(np.array(x), fs=n_per / period, nperseg=8 * n_per)
    peak = f[np.argmax(psd)]
    assert peak == pytest.approx(forcing_hz, abs=f[1] - f[0])
    others = psd[np.abs(f - forcing_hz) > 3 * (f[1] - f[0])]
    assert others.max() < 1e-6 * psd.max()


def test_period_2_map_is_classified_period_2():
    x = [0.3]
    for _ in range(2000):
        x.append(3.2 * x[-1] * (1 - x[-1]))
    samples = np.array(x[-300:])[:, None]
    n = an.return_period(samples / 1e-3, tol=1e-3, n_max=12)
    assert n == 2
    sys = an.map(lambda v: 3.2 * v * (1 - v), jac=lambda v: 3.2 * (1 - 2 * v))
    lam = an.largest_lyapunov(sys, [0.3], transient=1000, total=2000)
    cls, _ = an.classify_one(0, lam, 0.0, an.section_drift(samples / 1e-3), n, False, 0.01,
                             an.Thresholds())  # fmt: skip
    assert cls == "period-2" and lam < 0


def test_zero_one_test_separates_chaos_from_order():
    x = [0.3]
    for _ in range(3000):
        x.append(4.0 * x[-1] * (1 - x[-1]))
    assert an.zero_one_test(x[-2000:]) > 0.9
    assert an.zero_one_test(np.cos(0.7 * np.arange(2000)) + 0.3) < 0.1


def test_closed_curve_on_a_torus_section_and_not_on_a_cloud():
    theta = 2 * np.pi * ((np.sqrt(5) - 1) / 2 * np.arange(300) % 1)
    ring = np.c_[np.cos(theta), 0.5 * np.sin(theta), 0.1 * np.cos(theta), 0 * theta]
    assert an.closed_curve(ring)[0]
    cloud = np.random.default_rng(1).normal(size=(300, 4))
    assert not an.closed_curve(cloud)[0]


def test_regions_table():
    speeds = np.array([30.0, 31.0, 32.0, 33.0, 34.0])
    classes = ["period-1", "period-1", "chaotic", "chaotic", "period-1"]
    reg = an.regions(speeds, classes)
    assert [r["class"] for r in reg] == ["period-1", "chaotic", "period-1"]
    assert reg[0]["boundary_kmh"] == 31.5 and reg[1]["from_kmh"] == 32.0
    assert reg[-1]["boundary_kmh"] is None


@pytest.mark.slow
def test_half_car_short_transient_is_transient_and_default_is_periodic():
    """SPEC section 6: h = 15 mm gives period-1 after 60 s; a 5 s transient is not converged."""
    speeds = rc.kmh_to_ms(np.array([37.5, 54.2, 67.2]))
    long = an.constant_sweep(speeds)
    short = an.constant_sweep(speeds, numerics=rc.Numerics(transient=5.0))
    assert list(long["motion_class"].values) == ["period-1"] * 3
    assert all(c in ("transient", "undetermined") for c in short["motion_class"].values)
    assert np.all(long["lle"].values < -long["lle_uncertainty"].values)
    # the exponent is the slowest decay rate of the car, about -zeta * omega of the body mode
    assert np.all((long["lle"].values > -0.4) & (long["lle"].values < -0.1))


def test_lyapunov_lanes_do_not_change_the_section(short):
    speeds = rc.kmh_to_ms(np.array([40.0, 70.0]))
    a = rc.strobe_sweep(speeds, numerics=short)
    b = rc.strobe_sweep(speeds, numerics=short, lyapunov=True)
    np.testing.assert_array_equal(a["section"].values, b["section"].values)


@pytest.mark.slow
def test_continuation_sweep_runs_in_order(short):
    speeds = rc.kmh_to_ms(np.array([40.0, 41.0, 42.0]))
    down = an.constant_sweep(speeds, numerics=short, mode="down")
    assert np.all(np.diff(down["speed"].values) < 0)
    assert set(down["motion_class"].values) <= set(an.CLASSES) | {"period-1", "period-2"}


def test_halfcar_spectrum_on_a_periodic_orbit_is_its_floquet_exponents():
    """At 54.2 km/h the car rides a stable period-1 orbit: its eight Lyapunov exponents are the
    orbit's Floquet exponents ln|mu| / T, four complex pairs (a pair's two finite-record
    exponents straddle their common real part), and they sum to ln|det M| / T."""
    import ridechaos as rc
    from ridechaos.analysis import halfcar_orbit, halfcar_spectrum

    v = rc.kmh_to_ms(54.2)
    lam = np.sort(np.asarray(halfcar_spectrum(v)[0]))
    floquet = np.sort(np.asarray(halfcar_orbit(v).floquet_exponents))
    pairs = lam.reshape(4, 2).mean(axis=1)
    assert np.allclose(pairs, floquet.reshape(4, 2).mean(axis=1), rtol=2e-3)
    assert lam.sum() == pytest.approx(floquet.sum(), rel=1e-3)
