"""Bump crossing speeds (ridechaos.av): Autoware's and Apollo's rules, the fit, the files, and
the crossing speeds checked against ``ride``'s own evaluation of the same passes."""

from types import SimpleNamespace

import numpy as np
import pytest
import yaml

import ridechaos as rc
from ridechaos.av import (
    AutowareParams,
    BumpSpec,
    CrossingLimits,
    admissible_speeds,
    apollo_flag_line,
    apollo_speed,
    autoware_speed,
    bump_road,
    crossing_speeds,
    fit_autoware,
    plot_crossing_speeds,
    write_bumps_csv,
    write_speed_bump_param_yaml,
)
from ridechaos.comfort._road import ride_over_road
from ridechaos.units import kmh_to_ms

CAR = rc.vehicle_preset("passenger-car")
PAPER = rc.vehicle_preset("paper")


def ride_rows(bump, speeds_kmh, vehicle):
    """``ride``'s own evaluation (not the batched search): its road, its passes, its rows."""
    _, rows = ride_over_road(bump_road(bump), kmh_to_ms(np.asarray(speeds_kmh, float)), vehicle)
    return rows


def broken(row, lim: CrossingLimits):
    """The constraints a ``ride`` row breaks, written out here from the limits' definitions."""
    out = set()
    if row["status"] != "ok":
        return {"status"}
    if row["peak_body_acceleration_g"] > lim.peak_accel_g:
        out.add("peak_body_acceleration_g")
    for side in ("front", "rear"):
        if row[f"min_load_ratio_{side}"] <= lim.min_load_ratio:
            out.add(f"min_load_ratio_{side}")
        if row[f"travel_share_{side}"] is not None and row[f"travel_share_{side}"] > 1.0:
            out.add(f"travel_share_{side}")
        if row[f"stop_contact_s_{side}"] > 0:
            out.add(f"travel_share_{side}")
    if row["mtvv_seat"] > lim.max_mtvv:
        out.add("mtvv_seat")
    return out


# -- the stacks' own rules --------------------------------------------------------------------


def test_autoware_line_at_its_defaults():
    assert autoware_speed(0.05) == pytest.approx(10.0, abs=0.01)
    assert autoware_speed(0.175) == pytest.approx(7.5, abs=0.01)
    assert autoware_speed(0.30) == pytest.approx(5.0, abs=0.01)
    # clamped outside the heights: the end speeds, not the line extended
    assert autoware_speed(0.02) == autoware_speed(0.05)
    assert autoware_speed(0.45) == autoware_speed(0.30)
    v = autoware_speed(np.array([0.0, 0.05, 0.1, 0.3, 1.0]))
    assert v[0] == v[1] and v[-1] == v[-2] and v[2] == pytest.approx(9.0, abs=0.01)


def test_fit_recovers_a_line_it_was_given():
    true = AutowareParams(0.04, 0.22, 1.2, 3.1)
    h = np.random.default_rng(3).uniform(0.0, 0.35, 40)
    p, worst = fit_autoware(h, autoware_speed(h, true))
    assert worst < 1e-6
    for name in ("min_height", "max_height", "min_speed", "max_speed"):
        assert getattr(p, name) == pytest.approx(getattr(true, name), abs=1e-6)


def test_fit_reports_the_worst_error_where_speed_is_not_a_function_of_height():
    # two lengths at each height, different speeds: no line of height removes half the spread
    p, worst = fit_autoware([0.05, 0.05, 0.10, 0.10], [10.0, 20.0, 8.0, 16.0])
    assert worst == pytest.approx(5.0, abs=1e-6)
    assert autoware_speed(0.05, p) == pytest.approx(15.0, abs=1e-6)


def test_speed_bump_param_yaml_has_autowares_layout(tmp_path):
    p = AutowareParams(0.04, 0.2, 1.5, 4.0)
    path = write_speed_bump_param_yaml(tmp_path / "speed_bump.param.yaml", p)
    doc = yaml.safe_load(path.read_text())
    sb = doc["/**"]["ros__parameters"]["speed_bump"]
    assert set(sb) == {"slow_start_margin", "slow_end_margin", "print_debug_info",
                       "speed_calculation"}  # fmt: skip
    assert sb["speed_calculation"] == {"min_height": 0.04, "max_height": 0.2, "min_speed": 1.5,
                                       "max_speed": 4.0}  # fmt: skip


def test_apollo_one_speed_and_its_flag():
    assert apollo_speed() == pytest.approx(4.4704 * 3.6)
    line = apollo_flag_line([{"id": "a", "speed_kmh": 12.5}, {"id": "b", "speed_kmh": 9.0}])
    assert line == "--speed_bump_speed_limit=2.5000"
    with pytest.raises(ValueError, match="'b'"):
        apollo_flag_line([{"id": "a", "speed_kmh": 12.5}, {"id": "b", "speed_kmh": None}])


# -- crossing speeds --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def car_results():
    bumps = [BumpSpec("round-top", 0.075, 3.7, "circular"),
             BumpSpec("cosine", 0.06, 2.0, "cosine"),
             BumpSpec("limited", 0.075, 3.7, "circular", speed_limit_kmh=12.0)]  # fmt: skip
    return bumps, crossing_speeds(bumps, CAR, CrossingLimits(v_max_kmh=40.0))


def test_each_crossing_speed_holds_in_rides_own_pass_and_5_percent_faster_breaks(car_results):
    bumps, res = car_results
    lim = CrossingLimits(v_max_kmh=40.0)
    for b, r in zip(bumps[:2], res[:2], strict=True):
        assert r["speed_kmh"] is not None and r["binding"]["name"] != "speed_limit"
        at, faster = ride_rows(b, [r["speed_kmh"], 1.05 * r["speed_kmh"]], CAR)
        assert broken(at, lim) == set(), (b.id, at)
        assert r["binding"]["name"] in broken(faster, lim), (b.id, r["binding"], faster)
        # the reported figures are ride's, at that speed over the same bump
        for key in ("a_w_seat", "vdv_seat", "mtvv_seat", "peak_body_acceleration_g",
                    "min_load_ratio_front", "min_load_ratio_rear", "travel_share_front"):
            assert r["figures"][key] == pytest.approx(at[key], rel=1e-7, abs=1e-12), key
        assert r["binding"]["limit"] == {"mtvv_seat": lim.max_mtvv,
                                         "peak_body_acceleration_g": lim.peak_accel_g}.get(
            r["binding"]["name"], r["binding"]["limit"])  # fmt: skip


def test_the_next_grid_speed_up_breaks_the_binding_constraint(car_results):
    bumps, res = car_results
    lim = CrossingLimits(v_max_kmh=40.0)
    b, r = bumps[0], res[0]
    (up,) = ride_rows(b, [r["speed_kmh"] + 0.5], CAR)
    assert r["binding"]["name"] in broken(up, lim)
    assert r["binding"]["value"] == pytest.approx(up[r["binding"]["name"]], rel=1e-3)


def test_a_bump_held_down_by_its_speed_limit_says_so(car_results):
    _, res = car_results
    r = res[2]
    assert r["speed_kmh"] == 12.0
    assert r["binding"] == {"name": "speed_limit", "value": 12.0, "limit": 12.0}
    # the same bump without its limit goes faster: the limit was what bound
    assert res[0]["speed_kmh"] > 12.0


def test_the_overall_cap_binds_where_the_bump_allows_more():
    (r,) = crossing_speeds([BumpSpec("low", 0.03, 4.0, "cosine")], CAR,
                           CrossingLimits(v_max_kmh=15.0))  # fmt: skip
    assert r["speed_kmh"] == 15.0 and r["binding"]["name"] == "speed_limit"
    (row,) = ride_rows(BumpSpec("low", 0.03, 4.0, "cosine"), [15.0], CAR)
    assert broken(row, CrossingLimits()) == set()


def test_a_non_interval_admissible_set_gives_its_highest_speed():
    # the paper's car over a 50 mm x 1 m round hump: admissible at walking pace, not at about
    # 8-10 km/h (the body's pitch and heave are excited hardest there), admissible again up to
    # about 25 km/h: the answer is the upper part, not the end of the lower one
    bump = BumpSpec("short", 0.05, 1.0, "circular")
    lim = CrossingLimits(v_max_kmh=40.0)
    (r,) = crossing_speeds([bump], PAPER, lim)
    v = r["speed_kmh"]
    assert v > 20.0 and r["binding"]["name"] == "mtvv_seat"
    rows = ride_rows(bump, [5.0, 9.0, v, v + 0.5], PAPER)
    assert [broken(x, lim) == set() for x in rows] == [True, False, True, False]


def test_bad_bumps_are_refused_by_name():
    with pytest.raises(ValueError, match="bump 'neg'.*height_m"):
        crossing_speeds([BumpSpec("neg", -0.05, 3.7, "circular")], CAR)
    with pytest.raises(ValueError, match="bump 'odd'.*shape 'wedge'"):
        crossing_speeds([BumpSpec("odd", 0.05, 3.7, "wedge")], CAR)
    with pytest.raises(ValueError, match="bump 'long'.*length_m"):
        crossing_speeds([BumpSpec("long", 0.05, float("nan"), "cosine")], CAR)


def test_any_object_with_the_attributes_serves_and_autowares_tag_overrides(tmp_path):
    mb = SimpleNamespace(id="rb-7", regulatory_element=7, lanelet=3, s_m=12.0, length_m=4.0,
                         height_m=0.04, shape="cosine", slow_down_speed_kmh=7.0,
                         speed_limit_kmh=None)  # fmt: skip
    plain = BumpSpec("plain", 0.04, 4.0, "cosine")
    res = crossing_speeds([mb, plain], CAR, CrossingLimits(v_max_kmh=15.0), resolution_kmh=1.0)
    assert res[0]["id"] == "rb-7" and res[0]["autoware_kmh"] == 7.0
    assert res[1]["autoware_kmh"] == pytest.approx(autoware_speed(0.04))
    assert res[0]["speed_kmh"] == res[1]["speed_kmh"]
    path = write_bumps_csv(tmp_path / "bumps.csv", res)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("id,shape,height_m") and lines[1].startswith("rb-7,cosine,0.04")
    fig = plot_crossing_speeds(res)
    assert len(fig.axes[0].lines) == 3  # one bump group, Autoware's line, Apollo's constant


def test_admissible_speeds_agree_with_ride():
    bump = BumpSpec("c", 0.06, 2.0, "cosine")
    lim = CrossingLimits()
    got = admissible_speeds(bump, [10.0, 30.0], CAR, lim)
    rows = ride_rows(bump, [10.0, 30.0], CAR)
    for g, row in zip(got, rows, strict=True):
        assert g["admissible"] == (broken(row, lim) == set())
        assert g["figures"]["mtvv_seat"] == pytest.approx(row["mtvv_seat"], rel=1e-7)


@pytest.mark.slow
def test_the_coarse_scan_finds_what_the_whole_grid_scan_finds():
    bumps = [BumpSpec(f"b{k}", h, L, s) for k, (s, h, L) in enumerate(
        [("trapezoid", 0.05, 0.3), ("cosine", 0.05, 0.5), ("circular", 0.05, 1.0),
         ("circular", 0.075, 3.7), ("flat-top", 0.1, 7.0), ("parabolic", 0.08, 2.5)])]
    for car in (CAR, PAPER):
        fast = crossing_speeds(bumps, car)
        full = crossing_speeds(bumps, car, coarse_kmh=None)
        assert [r["speed_kmh"] for r in fast] == [r["speed_kmh"] for r in full]
        for b, r in zip(bumps, fast, strict=True):
            if r["speed_kmh"] is None or r["binding"]["name"] == "speed_limit":
                continue
            at, up = ride_rows(b, [r["speed_kmh"], r["speed_kmh"] + 0.5], car)
            assert broken(at, CrossingLimits()) == set()
            assert r["binding"]["name"] in broken(up, CrossingLimits())


def test_the_binding_constraint_is_the_most_broken_one():
    from ridechaos.av import failures

    lim = CrossingLimits()
    fig = {"status": "ok", "peak_body_acceleration_g": 0.55, "min_load_ratio_front": 0.3,
           "min_load_ratio_rear": 0.2, "travel_share_front": 0.5, "travel_share_rear": 0.4,
           "mtvv_seat": 1.6}  # fmt: skip
    assert [f["name"] for f in failures(fig, lim)] == ["mtvv_seat", "peak_body_acceleration_g"]
    fig.update(mtvv_seat=0.7, travel_share_rear=1.2)
    assert [f["name"] for f in failures(fig, lim)] == ["travel_share_rear",
                                                        "peak_body_acceleration_g"]
    assert failures({**fig, "peak_body_acceleration_g": 0.1, "travel_share_rear": 0.9}, lim) == []


# bumps and limits under which each kind of constraint binds somewhere: the comfort limit, the
# body's acceleration, the tyre load (front and rear), the speed cap, and none admissible
REFERENCE_CASES = [
    (CAR, CrossingLimits(),
     [BumpSpec("cosine", 0.0631, 2.004, "cosine", speed_limit_kmh=20.4),
      BumpSpec("short-tall", 0.1008, 0.385, "trapezoid"),
      BumpSpec("low-round", 0.0432, 3.813, "circular")]),
    (CAR, CrossingLimits(peak_accel_g=0.12, min_load_ratio=0.55, max_mtvv=5.0),
     [BumpSpec("round-top", 0.075, 3.7, "circular"), BumpSpec("short", 0.06, 0.5, "trapezoid"),
      BumpSpec("table", 0.075, 6.0, "flat-top")]),
    (CAR, CrossingLimits(peak_accel_g=2.0, min_load_ratio=0.75, max_mtvv=5.0),
     [BumpSpec("round-top", 0.075, 3.7, "circular"), BumpSpec("table", 0.075, 6.0, "flat-top")]),
    (PAPER, CrossingLimits(v_max_kmh=40.0), [BumpSpec("round-top", 0.075, 3.7, "circular")]),
]  # fmt: skip


def test_the_fast_search_answers_as_the_reference_search():
    """The search's kernel stops passes at their first broken constraint and judges them on its
    own figures away from the limits; the reference path (``_reference``: ``roads_kernel``, every
    pass whole, ``_measure``) must give the same speeds, bindings, figures and scans."""
    names = set()
    for vehicle, lim, bumps in REFERENCE_CASES:
        fast = crossing_speeds(bumps, vehicle, lim)
        ref = crossing_speeds(bumps, vehicle, lim, _reference=True)
        for f, r in zip(fast, ref, strict=True):
            assert f["speed_kmh"] == r["speed_kmh"], f["id"]
            assert f["binding"] == r["binding"], f["id"]
            assert f["figures"] == r["figures"], f["id"]
            assert f["search"] == r["search"], f["id"]
            names.add((r["binding"]["name"], r["speed_kmh"] is None))
    # the cases reach every kind of verdict (else the comparison could not fail where it matters)
    assert {n for n, _ in names} >= {"mtvv_seat", "speed_limit", "peak_body_acceleration_g",
                                     "min_load_ratio_front", "min_load_ratio_rear"}
    assert any(none for _, none in names)
