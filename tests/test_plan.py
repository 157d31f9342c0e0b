"""The speed planner: limits honoured by the continuous pass, the optimum's sense, the grid's
convergence, and refusals."""

import json
import subprocess
import sys

import numpy as np
import pytest

import ridechaos as rc
from ridechaos import road as R
from ridechaos.plan import NoAdmissiblePlan, PlanGrid, PlanLimits, plan_speed

CAR = rc.vehicle_preset("passenger-car")
LIMITS = PlanLimits(v_max_kmh=50.0)


@pytest.fixture(scope="module")
def watts_plan():
    road = R.preset("watts", count=2, spacing=60, run_in=100)
    return road, plan_speed(road, CAR, LIMITS, v_start_kmh=50.0, refine=False)


def test_a_flat_road_is_driven_at_the_limit_everywhere():
    road = R.RoadProfile([0.0, 150.0], [0.0, 0.0])
    res = plan_speed(road, CAR, LIMITS)
    np.testing.assert_allclose(res["boundary_speed_kmh"], 50.0, rtol=1e-12)
    np.testing.assert_allclose(rc.ms_to_kmh(res["v"]), 50.0, rtol=1e-9)
    assert res["final"]["all_constraints_hold"]


def test_every_constraint_holds_at_every_sample_of_the_final_pass(watts_plan):
    _, res = watts_plan
    fin, tr = res["final"], res["trace"]
    assert fin["status"] == "ok" and fin["all_constraints_hold"], fin["checks"]
    assert np.max(np.abs(tr["a_body"])) <= LIMITS.peak_accel_g * CAR.g
    assert np.min(tr["load_ratio"]) > LIMITS.min_load_ratio
    t, v = res["t"], res["v"]
    a = np.gradient(v, t)
    assert np.max(np.abs(a)) <= LIMITS.a_max * (1 + 1e-6)
    assert np.max(np.abs(np.gradient(a, t))) <= LIMITS.jerk_max * (1 + 1e-6)
    assert np.max(rc.ms_to_kmh(v)) <= LIMITS.v_max_kmh + 1e-9
    assert fin["stop_contact_s_front"] == fin["stop_contact_s_rear"] == 0.0


def test_an_uncomfortable_hump_gets_a_deceleration_before_and_an_acceleration_after(watts_plan):
    """At the limit the Watts hump puts the passenger car on its stops and lifts a tyre; the plan
    slows down before each hump and speeds up after it."""
    road, res = watts_plan
    s, v = res["s"], rc.ms_to_kmh(res["v"])
    for hump in (100.0, 160.0):
        at = np.interp(hump + 1.85, s, v)
        assert np.interp(hump - 25.0, s, v) > at + 5.0
        assert np.interp(hump + 25.0, s, v) > at + 5.0
    # and at the limit, the constant speed breaks the constraints
    from ridechaos.plan._compare import _constant
    from ridechaos.plan._planner import drive

    fin, _ = drive(road, CAR, *_constant(road, CAR, rc.kmh_to_ms(50.0)), LIMITS)
    assert not fin["all_constraints_hold"]


def test_a_heavier_time_weight_never_lengthens_the_trip():
    road = R.preset("uk-round-top", count=2, spacing=50, run_in=60)
    grid = PlanGrid(5.0, 2.5)
    times = [plan_speed(road, CAR, LIMITS, grid, w, check=False)["grid_time_s"]
             for w in (0.05, 0.3, 1.0, 5.0, 1e6)]  # fmt: skip
    assert all(b <= a + 1e-9 for a, b in zip(times, times[1:], strict=False)), times
    # a very large weight gives the fastest admissible profile: discomfort left out
    from ridechaos.plan._planner import dp_plan, stretch_table

    edges, v, energy, ok, _ = stretch_table(road, CAR, LIMITS, grid)
    _, _, fastest = dp_plan(edges, v, 0 * energy, ok, 1.0, LIMITS.a_max,
                            np.full(edges.size - 1, v.max()))  # fmt: skip
    assert times[-1] == pytest.approx(fastest, rel=1e-12)
    assert times[0] > fastest


def test_refining_the_grid_moves_time_and_comfort_by_less_than_3_percent(watts_plan):
    road, res = watts_plan
    fine = plan_speed(road, CAR, LIMITS, PlanGrid(1.25, 0.625), v_start_kmh=50.0, refine=False)
    a, b = res["final"], fine["final"]
    assert abs(b["time_s"] / a["time_s"] - 1) < 0.03
    assert abs(b["vdv_seat"] / a["vdv_seat"] - 1) < 0.03


def test_impossible_limits_are_refused():
    road = R.preset("watts", count=1, run_in=30)
    with pytest.raises(NoAdmissiblePlan, match="no speed"):
        plan_speed(road, CAR, PlanLimits(v_max_kmh=50.0, v_min_kmh=30.0, peak_accel_g=0.05))


@pytest.mark.parametrize("args, hint", [
    (["--v-min", "60", "--v-max", "50"], "v_min_kmh"),
    (["--road", "nosuch"], "--road"),
    (["--road", "watts:run_in=30", "--v-min", "30", "--peak-accel", "0.05"], "no speed"),
    (["--time-weight", "0"], "--time-weight"),
    (["--v-start", "80"], "--v-start"),
])  # fmt: skip
def test_bad_plan_input_is_one_line_and_exit_2(args, hint, tmp_path):
    res = subprocess.run([sys.executable, "-m", "ridechaos", "plan", *args, "--out",
                          str(tmp_path / "x")], capture_output=True, text=True)  # fmt: skip
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and hint in lines[0], res.stderr
    assert not (tmp_path / "x").exists() or not any((tmp_path / "x").iterdir())


@pytest.mark.slow
def test_plan_command_writes_the_profile_and_the_comparison(tmp_path):
    out = tmp_path / "p"
    res = subprocess.run([sys.executable, "-m", "ridechaos", "plan", "--vehicle", "passenger-car",
                          "--road", "watts:count=1,run_in=80", "--v-start", "50", "--json",
                          "--out", str(out)], capture_output=True, text=True, check=True)
    obj = json.loads(res.stdout)
    assert obj["final"]["all_constraints_hold"]
    names = [r["strategy"] for r in obj["comparison"]]
    assert names[0] == "planned" and any("limit" in n for n in names)
    header = (out / "plan.csv").read_text().splitlines()[0]
    assert header == "s_m,v_kmh,t_s,a_x"
    # the speed table is judged over the same road by plan --evaluate: the plan's own J
    ev = subprocess.run([sys.executable, "-m", "ridechaos", "plan", "--vehicle", "passenger-car",
                         "--road", "watts:count=1,run_in=80", "--evaluate",
                         str(out / "speed_table.csv"), "--json"],
                        capture_output=True, text=True, check=True)  # fmt: skip
    got = json.loads(ev.stdout)
    assert got["cost_J"] == pytest.approx(obj["final"]["cost_J"], rel=1e-9)
    assert got["all_constraints_hold"]


def test_a_time_budget_raises_the_weight_just_enough():
    road = R.preset("uk-round-top", count=2, spacing=50, run_in=60)
    grid = PlanGrid(5.0, 2.5)
    slow = plan_speed(road, CAR, LIMITS, grid, 0.05, check=False)
    fast = plan_speed(road, CAR, LIMITS, grid, 1e6, check=False)
    budget = 0.5 * (slow["grid_time_s"] + fast["grid_time_s"])
    res = plan_speed(road, CAR, LIMITS, grid, 0.05, check=False, time_budget=budget)
    assert res["grid_time_s"] <= budget
    assert res["time_weight"] > 0.05
    # just enough: a slightly smaller weight misses the budget
    under = plan_speed(road, CAR, LIMITS, grid, res["time_weight"] / 1.01, check=False)
    assert under["grid_time_s"] > budget
    with pytest.raises(NoAdmissiblePlan, match="time budget"):
        plan_speed(road, CAR, LIMITS, grid, 1.0, check=False,
                   time_budget=0.9 * fast["grid_time_s"])  # fmt: skip
