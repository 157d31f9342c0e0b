"""The stacks' bump rules as speed histories, the motion sickness dose, and the comparison."""

import math

import numpy as np
import pytest

from ridechaos import road as R
from ridechaos import vehicle_preset
from ridechaos.av import (
    APOLLO,
    AUTOWARE,
    KnownBump,
    compare_stacks,
    road_bumps,
    sickness_doses,
    stack_plan,
    stack_profile,
)
from ridechaos.av._autoware import autoware_speed
from ridechaos.comfort._iso2631 import msdv, weighting
from ridechaos.units import kmh_to_ms

# ISO 2631-1:1997 Table 3, the Wf column (motion sickness): weighting factors x 1000 at the
# one-third-octave frequencies 0.02-4 Hz (band numbers -17 to 6), the standard's table as
# reproduced in a public MATLAB script that compares approximations of Wf with it; the
# standard's own parameters (Table A.2) reproduce every entry to half a unit of its last digit.
TABLE3_WF = {0.02: 24.2, 0.025: 37.7, 0.0315: 59.7, 0.04: 97.1, 0.05: 157, 0.063: 267,
             0.08: 461, 0.1: 695, 0.125: 895, 0.16: 1006, 0.2: 992, 0.25: 854, 0.315: 619,
             0.4: 384, 0.5: 224, 0.63: 116, 0.8: 53.0, 1.0: 23.5, 1.25: 9.98, 1.6: 3.77,
             2.0: 1.55, 2.5: 0.64, 3.15: 0.25, 4.0: 0.097}  # fmt: skip


def _half_unit(x: float) -> float:
    """Half a unit of the last digit of a table entry as printed (three figures, 0.64 and 0.25
    two)."""
    text = repr(x)
    if x in (0.64, 0.25):
        return 0.005
    if "." in text and not text.endswith(".0"):
        return 0.5 * 10.0 ** -len(text.split(".")[1])
    return 0.5 if x >= 100 else 0.05


def test_wf_matches_the_standards_table_within_its_rounding():
    f = np.array(list(TABLE3_WF))
    got = np.abs(weighting(f, "Wf")) * 1000
    for fi, g in zip(f, got, strict=True):
        want = TABLE3_WF[float(fi)]
        assert abs(g - want) <= _half_unit(want) + 1e-9, (fi, g, want)


def test_msdv_of_a_sinusoid_is_weight_times_amplitude_times_root_half_duration():
    fs, f0, amp, periods = 50.0, 0.5, 0.8, 60
    n = int(periods * fs / f0)
    t = np.arange(n) / fs
    dose = msdv(amp * np.sin(2 * np.pi * f0 * t), fs)
    w = abs(weighting(f0, "Wf"))
    assert w == pytest.approx(TABLE3_WF[0.5] / 1000, abs=0.0005)
    assert dose == pytest.approx(w * amp * math.sqrt(n / fs / 2), rel=1e-9)


def test_msdv_padded_counts_the_response_after_the_record():
    # a burst of 0.5 Hz in a quiet record: the padded dose is the periodic one of the burst, to
    # the little that leaks outside the burst's band
    fs, f0, amp = 20.0, 0.5, 1.0
    t = np.arange(int(50 / f0 * fs)) / fs
    a = amp * np.sin(2 * np.pi * f0 * t)
    periodic = msdv(a, fs)
    padded = msdv(a, fs, pad=True)
    assert padded == pytest.approx(periodic, rel=0.03)
    # and the dose of a record at rest is zero
    assert msdv(np.zeros(1000), fs, pad=True) == 0.0


# -- the stacks' histories ---------------------------------------------------------------------


def _road():
    return R.humps("trapezoid", 0.075, 0.5, ramp=0.125, run_in=120, run_out=120)


@pytest.mark.parametrize("stack, limits", [("autoware", AUTOWARE.normal), ("apollo", APOLLO.normal)])
def test_stack_profile_kinematics_stay_within_the_stacks_limits(stack, limits):
    p = stack_plan(_road(), stack, 50.0, wheelbase=2.7)
    assert p["limits_used"] == ["normal"]
    eps = 1e-9
    assert np.max(p["a"]) <= limits.accel + eps
    assert -np.min(p["a"]) <= limits.decel + eps
    assert np.max(p["jerk"]) <= limits.jerk_up + eps
    assert -np.min(p["jerk"]) <= limits.jerk_down + eps
    # the limits are used: braking runs at the full jerk (not an instant change of acceleration)
    assert -np.min(p["jerk"]) == pytest.approx(limits.jerk_down)
    # the sampled acceleration is the derivative of the sampled speed
    mid = np.gradient(p["v"], p["t"])[5:-5]
    assert np.max(np.abs(mid - p["a"][5:-5])) < 0.02
    # the speed never passes the lane's limit, and the history ends where the road does
    assert np.max(p["v"]) <= kmh_to_ms(50.0) + 1e-12
    assert p["s"][-1] == pytest.approx(_road().end + 2.7, abs=1e-9)
    assert np.trapezoid(p["v"], p["t"]) == pytest.approx(p["distance"], abs=1e-3)


def test_a_jerk_limited_change_takes_as_long_as_the_limits_say():
    # 50 km/h down to Apollo's 16.09 km/h: a triangle of deceleration (the change is too small to
    # reach 6 m/s^2 at those jerks), peak a_p = sqrt(dv / (1/8 + 1/4)), time a_p/4 + a_p/2
    p = stack_plan([KnownBump(200.0, 1.0, 0.05)], "apollo", 50.0, wheelbase=2.0, distance=400.0)
    dv = kmh_to_ms(50.0) - 4.4704
    peak = math.sqrt(dv / (0.5 * (1 / 4 + 1 / 2)))
    assert -np.min(p["a"]) == pytest.approx(peak, rel=1e-3)
    braking = p["t"][p["a"] < -1e-9]
    assert braking[-1] - braking[0] == pytest.approx(peak / 4 + peak / 2, abs=0.02)


@pytest.mark.parametrize("stack", ["autoware", "apollo"])
def test_zone_speed_holds_over_the_whole_zone(stack):
    road = _road()
    wb = 2.7
    p = stack_plan(road, stack, 50.0, wheelbase=wb, dt=0.002)
    want = 4.4704 if stack == "apollo" else kmh_to_ms(autoware_speed(0.075))
    (z,) = p["zones"]
    # the zone: front axle 1 m before the bump to rear axle 1 m after it
    assert z["start"] == pytest.approx(120.0 - 1.0)
    assert z["end"] == pytest.approx(120.5 + 1.0 + wb)
    inside = (p["s"] >= z["start"]) & (p["s"] <= z["end"])
    assert np.all(np.abs(p["v"][inside] - want) < 1e-9)
    # and it is reached there, not later: just before the zone the car is still braking
    before = (p["s"] < z["start"]) & (p["s"] > z["start"] - 0.5)
    assert np.all(p["v"][before] > want) and np.all(p["a"][before] <= 0)


def test_two_bumps_close_together_share_one_zone_at_the_lower_speed():
    bumps = [KnownBump(100.0, 0.5, 0.05), KnownBump(103.0, 3.7, 0.20)]
    p = stack_plan(bumps, "autoware", 50.0, wheelbase=2.5, distance=300.0)
    (z,) = p["zones"]
    assert z["speed"] == pytest.approx(kmh_to_ms(autoware_speed(0.20)))
    assert z["start"] == pytest.approx(99.0) and z["end"] == pytest.approx(103.0 + 3.7 + 1 + 2.5)


def test_autoware_falls_back_on_its_hard_limits_and_refuses_beyond_them():
    # 50 km/h to 10 km/h: within 69 m only the hard deceleration (2.5 m/s^2) makes it (the
    # normal 1 m/s^2 needs about 100 m, the hard limits about 51 m)
    p = stack_plan([KnownBump(70.0, 0.5, 0.05)], "autoware", 50.0, wheelbase=2.5, distance=200.0)
    assert p["limits_used"] == ["hard"]
    assert -np.min(p["a"]) > 1.0 and -np.min(p["a"]) <= 2.5 + 1e-9
    with pytest.raises(ValueError, match="cannot reach"):
        stack_plan([KnownBump(15.0, 0.5, 0.05)], "autoware", 50.0, wheelbase=2.5,
                   distance=100.0)  # fmt: skip


def test_road_bumps_finds_the_knots_of_each_hump():
    road = R.preset("flat-top-table", run_in=50, run_out=30, count=2, spacing=40)
    b = road_bumps(road)
    assert [x.start for x in b] == pytest.approx([50.0, 90.0])
    assert all(x.length == pytest.approx(7.0 + 2 * 13 * 0.075) for x in b)
    assert all(x.height == pytest.approx(0.075) for x in b)


def test_stack_profile_refuses_bad_input():
    with pytest.raises(ValueError, match="stack"):
        stack_profile(_road(), "waymo")
    with pytest.raises(ValueError, match="distance"):
        stack_profile([KnownBump(50.0, 1.0, 0.05)], "apollo")
    with pytest.raises(ValueError, match="v_start"):
        stack_profile(_road(), "apollo", 30.0, v_start_kmh=40.0)


# -- the comparison ----------------------------------------------------------------------------


@pytest.mark.slow
def test_comparison_rows_equal_an_independent_drive_of_the_same_history():
    from ridechaos.plan import PlanLimits, drive

    road = R.preset("uk-round-top", run_in=120, run_out=120)
    car = vehicle_preset("passenger-car")
    rows = compare_stacks(road, car, cruise_kmh=50.0)
    assert [r["strategy"] for r in rows] == ["ridechaos plan", "autoware", "apollo"]
    limits = PlanLimits(v_max_kmh=50.0)
    for r in rows[1:]:
        t, v = stack_profile(road, r["strategy"], 50.0, wheelbase=car.wheelbase)
        np.testing.assert_allclose(r["v"], v, rtol=0, atol=1e-12)
        fin, _ = drive(road, car, t, v, limits)
        assert r["time_s"] == pytest.approx(fin["time_s"], rel=1e-12)
        assert r["a_w"] == pytest.approx(fin["a_w_seat"], rel=1e-9)
        assert r["vdv"] == pytest.approx(fin["vdv_seat"], rel=1e-9)
        assert r["mtvv"] == pytest.approx(fin["mtvv_seat"], rel=1e-9)
        assert r["peak_g"] == pytest.approx(fin["peak_body_acceleration_g"], rel=1e-9)
        assert r["min_load_ratio"] == pytest.approx(fin["min_load_ratio"], rel=1e-9)
        assert r["broken"][:len([k for k, ok in fin["checks"].items() if not ok])] == [
            k for k, ok in fin["checks"].items() if not ok]  # fmt: skip
        dose = sickness_doses(road, car, t, v)
        assert r["msdv_x"] == pytest.approx(dose["msdv_x"], rel=1e-9)
        assert r["msdv_z"] == pytest.approx(dose["msdv_z"], rel=1e-9)
    # Autoware drives the hump at 9.5 km/h, Apollo at 16.09 km/h, the plan faster than both
    assert rows[1]["min_speed_kmh"] == pytest.approx(autoware_speed(0.075), abs=1e-6)
    assert rows[2]["min_speed_kmh"] == pytest.approx(16.09, abs=0.01)
    assert rows[0]["time_s"] < rows[2]["time_s"] < rows[1]["time_s"]


def test_sickness_dose_of_a_constant_speed_on_flat_road_is_nil_and_braking_makes_one():
    car = vehicle_preset("passenger-car")
    road = R.humps("trapezoid", 0.0, 0.5, run_in=60, run_out=60)  # a hump of zero height
    t = np.linspace(0.0, 12.0, 1201)
    flat = sickness_doses(road, car, t, np.full(t.size, 10.0))
    assert flat["msdv_x"] < 1e-9 and flat["msdv_z"] < 1e-9
    # a slow brake and pull-away at 0.16 Hz (Wf's most sensitive band), 1 m/s^2 peak
    v = 10.0 - (1.0 / (2 * np.pi * 0.16)) * np.sin(2 * np.pi * 0.16 * t)
    dose = sickness_doses(road, car, t, v)
    assert dose["msdv_x"] > 0.5
    assert dose["msdv"] == pytest.approx(math.hypot(dose["msdv_x"], dose["msdv_z"]))
