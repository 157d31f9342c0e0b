"""The classifier rule by rule, on synthetic evidence, and the order in which the rules apply;
the evidence functions on sets whose answer is known; the speed advice's ranking."""

import numpy as np
import pytest
import xarray as xr

from ridechaos import analysis as an
from ridechaos.comfort import AdviceLimits, advise_speeds

TH = an.Thresholds()  # z = 3, tol = 1e-3
FLOOR = 0.02


def classify(status=0, lle=-0.2, unc=0.001, drift=0.0, period=1, closed=False, floor=FLOOR):
    return an.classify_one(status, lle, unc, drift, period, closed, floor, TH)[0]


def test_period_n_needs_a_return_and_no_drift():
    assert classify(period=1) == "period-1"
    assert classify(period=3) == "period-3"
    assert classify(period=2, drift=0.5 * TH.tol) == "period-2"
    # returns but still drifts: a ringing transient, not an orbit
    assert classify(period=2, drift=2 * TH.tol) == "transient"


def test_diverged_comes_first():
    assert classify(status=1) == "diverged"
    assert classify(status=1, lle=5.0, closed=True) == "diverged"
    assert classify(lle=np.nan) == "diverged"


def test_chaotic_needs_a_positive_exponent_beyond_its_band():
    # band = max(3 * 0.01, 0.02) = 0.03
    assert classify(lle=0.031, unc=0.01, period=0) == "chaotic"
    assert classify(lle=0.029, unc=0.01, period=0, closed=True) == "quasi-periodic"
    # the floor dominates when the uncertainty is tiny
    assert classify(lle=0.019, unc=1e-6, period=0, closed=True) == "quasi-periodic"
    assert classify(lle=0.021, unc=1e-6, period=0) == "chaotic"
    # an unknown uncertainty makes every exponent indistinguishable from zero
    assert classify(lle=10.0, unc=np.nan, period=0) == "undetermined"
    # chaotic wins over a section that looks periodic (rules in order)
    assert classify(lle=0.5, unc=0.01, period=1, drift=0.0) == "chaotic"


def test_quasi_periodic_needs_a_zero_exponent_and_a_closed_curve():
    assert classify(lle=0.0, unc=0.001, period=0, drift=0.05, closed=True) == "quasi-periodic"
    assert classify(lle=0.0, unc=0.001, period=0, drift=0.05, closed=False) == "undetermined"
    # a negative exponent beyond its band on a closed curve: still converging, transient
    assert classify(lle=-0.2, unc=0.001, period=0, drift=0.05, closed=True) == "transient"


def test_transient_and_undetermined():
    assert classify(lle=-0.2, unc=0.001, period=0, drift=0.1) == "transient"
    assert classify(lle=-0.01, unc=0.001, period=0, drift=0.1) == "undetermined"


def test_lle_estimate_divides_by_the_elapsed_time():
    # constant stretch per period: exponent = stretch / T, whatever T is
    for period in (0.05, 0.2, 1.3):
        ls = np.full((1, 100), -0.01)
        lle, unc = an.lle_estimate(ls, [period])
        assert lle[0] == pytest.approx(-0.01 / period, rel=1e-12)
        assert unc[0] == pytest.approx(0.0, abs=1e-15)
    # an oscillating finite-time exponent: the running mean still moves over the second half
    ls = np.tile([0.1, -0.1], 50)[None, :]
    lle, unc = an.lle_estimate(ls, [0.5])
    assert lle[0] == pytest.approx(0.0, abs=1e-15)
    assert unc[0] == pytest.approx(0.1 / 0.5 / 51, rel=1e-9)
    lle, _ = an.lle_estimate(np.array([[0.1, np.inf]]), [1.0])
    assert np.isnan(lle[0])


def test_return_period_and_drift_on_known_sets():
    k = np.arange(120)
    period3 = np.stack([np.cos(2 * np.pi * k / 3), np.sin(2 * np.pi * k / 3)], axis=1)
    assert an.return_period(period3, tol=1e-9, n_max=12) == 3
    assert an.section_drift(period3[None])[0] == pytest.approx(0.0, abs=1e-12)
    # a decaying transient nearly repeats at its end but not over the whole record
    decay = period3 * np.exp(-0.05 * k)[:, None]
    assert an.return_period(decay, tol=1e-3, n_max=12) == 0
    assert an.section_drift(decay[None])[0] > 0.5
    # an irrational rotation: no period, little drift, a closed curve
    torus = np.stack([np.cos(2 * np.pi * k * 0.6180339887), np.sin(2 * np.pi * k * 0.6180339887)],
                     axis=1)  # fmt: skip
    assert an.return_period(torus, tol=1e-3, n_max=12) == 0
    assert an.section_drift(torus[None])[0] < 0.2
    assert an.closed_curve(torus)[0]
    cloud = np.random.default_rng(1).normal(size=(120, 2))
    assert not an.closed_curve(cloud)[0]


def test_classify_sweep_uses_the_road_period_for_the_exponent():
    """A synthetic sweep on a 2 m road: the exponent is the stretch over L_p / v, not 1 / v."""
    speeds = np.array([10.0, 20.0])
    n = 60
    sec = np.zeros((2, n, 8))
    ds = xr.Dataset({"section": (("speed", "sample", "variable"), sec),
                     "status": ("speed", np.zeros(2, dtype=np.int8)),
                     "log_stretch": (("speed", "sample"), np.full((2, n), -0.02))},
                    coords={"speed": speeds})  # fmt: skip
    from ridechaos import HumpField, Vehicle

    road = HumpField(S1=0.5, S2=1.5)
    out = an.classify_sweep(ds, Vehicle(), road)
    np.testing.assert_allclose(out["lle"].values, -0.02 / (2.0 / speeds), rtol=1e-12)
    assert list(out["motion_class"].values) == ["period-1", "period-1"]


def _sweep_and_measures(classes, a_v, lift=None, travel=None):
    m = len(classes)
    ds = xr.Dataset({"motion_class": ("speed", np.array(classes))},
                    coords={"speed_kmh": ("speed", np.arange(30.0, 30.0 + m))})  # fmt: skip
    lift = lift or [0.0] * m
    travel = travel or [0.01] * m
    measures = [{"status": "ok", "a_v_total": a, "vdv_seat": 1.0, "tyre_load_peak": [0.1, 0.1],
                 "lift_off_fraction": [lo, 0.0], "travel_peak": [tr, tr]}
                for a, lo, tr in zip(a_v, lift, travel, strict=True)]  # fmt: skip
    return ds, measures


def test_advice_windows_are_ranked_most_comfortable_first():
    classes = ["period-1"] * 3 + ["chaotic"] + ["period-1"] * 2 + ["transient"] + ["period-1"] * 2
    a_v = [0.5, 0.6, 0.55, 0.1, 0.2, 0.3, 0.1, 0.4, 0.45]
    ds, measures = _sweep_and_measures(classes, a_v)
    out = advise_speeds(ds, measures, AdviceLimits())
    w = out["windows"]
    assert [(x["from_kmh"], x["to_kmh"]) for x in w] == [(34.0, 35.0), (37.0, 38.0), (30.0, 32.0)]
    assert [x["rank"] for x in w] == [1, 2, 3]
    assert w[0]["a_v_mean"] == pytest.approx(0.25)
    assert [r["advised"] for r in out["speeds"]] == [c == "period-1" for c in classes]


def test_advice_refuses_each_limit():
    classes = ["period-1"] * 4
    ds, measures = _sweep_and_measures(classes, [0.2, 0.7, 0.2, 0.2], lift=[0, 0, 0.01, 0],
                                       travel=[0.01, 0.01, 0.01, 0.09])  # fmt: skip
    out = advise_speeds(ds, measures, AdviceLimits())
    rows = out["speeds"]
    assert [r["advised"] for r in rows] == [True, False, False, False]
    assert "a_v" in rows[1]["reasons"][0]
    assert "off the road" in rows[2]["reasons"][0]
    assert "travel" in rows[3]["reasons"][0]
    relaxed = advise_speeds(ds, measures, AdviceLimits(max_total=1.0, max_lift_off=0.05,
                                                        max_travel=0.1))  # fmt: skip
    assert all(r["advised"] for r in relaxed["speeds"])


def test_exponents_extend_their_record_until_they_have_converged():
    """On the periodic orbit the extended exponent is the Floquet exponent; on the chaotic set
    at 90 mm / 29.5 km/h the 300-period estimate is not yet converged, the record extends itself
    and the exponent stays positive beyond its uncertainty. Whether a given cap suffices is a
    statistic of one chaotic trajectory (its last bits change with the build: 19,200 periods
    suffice without fused multiply-adds and fall just short with them), so the test asks for
    convergence under a cap of 76,800 periods, where the uncertainty is a third of the bound."""
    import ridechaos as rc
    from ridechaos.analysis import extended_exponents, halfcar_orbit

    v = rc.kmh_to_ms(54.2)
    e = extended_exponents([v], rc.Vehicle(), rc.HumpField(), rc.Numerics())
    assert e["converged"][0]
    floquet = float(np.max(halfcar_orbit(v).floquet_exponents))
    assert e["lle"][0] == pytest.approx(floquet, abs=e["uncertainty"][0])
    road = rc.HumpField(h=0.09)
    chaotic = [rc.kmh_to_ms(29.5)]
    c = extended_exponents(chaotic, rc.Vehicle(), road, rc.Numerics())
    assert c["periods"][0] > 300  # 300 periods were not enough
    assert c["lle"][0] > c["uncertainty"][0] > 0  # positive beyond its uncertainty
    # converged means within a tenth of itself; not converged means the cap was reached
    assert (c["uncertainty"][0] < 0.1 * c["lle"][0]) == c["converged"][0]
    assert c["converged"][0] or c["periods"][0] == 19200
    long = extended_exponents(chaotic, rc.Vehicle(), road, rc.Numerics(), max_periods=76800)
    assert long["converged"][0] and long["lle"][0] > 0
    assert long["uncertainty"][0] < 0.1 * long["lle"][0]
    capped = extended_exponents([rc.kmh_to_ms(29.5)], rc.Vehicle(), road, rc.Numerics(),
                                rel=1e-6, max_periods=1200)  # fmt: skip
    assert not capped["converged"][0] and capped["periods"][0] == 1200
