"""The plan as the optimum of the continuous problem: the refinement on the real pass, the final
check at every RK4 step, exports that re-check exactly, ``plan --evaluate``, comparison rows that
start where the plan starts, and the grid-or-limit diagnosis."""

import csv
import math

import numpy as np
import pytest

import ridechaos as rc
from ridechaos import road as R
from ridechaos.cli._main import main as ridechaos_main
from ridechaos.plan import PlanGrid, PlanLimits, drive, plan_speed
from ridechaos.plan._compare import _constant, compare, decelerate_recipe
from ridechaos.plan._refine import Phases, dip_profile

CAR = rc.vehicle_preset("passenger-car")
LIMITS = PlanLimits(v_max_kmh=50.0)
ROAD_TEXT = "watts:count=1,run_in=60"
ROAD = R.preset("watts", count=1, run_in=60)


def run(args, capfd):
    """``ridechaos ARGS`` in this process: ``(exit status, stdout, stderr)``."""
    capfd.readouterr()
    rc_ = ridechaos_main(args)
    got = capfd.readouterr()
    return rc_, got.out, got.err


@pytest.fixture(scope="module")
def small_plan(tmp_path_factory):
    """The CLI's plan over one Watts hump from 50 km/h, with its files."""
    import json
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("plan")
    res = subprocess.run([sys.executable, "-m", "ridechaos", "plan", "--vehicle",
                          "passenger-car", "--road", ROAD_TEXT, "--v-start", "50", "--no-compare",
                          "--ds", "5", "--dv", "2.5", "--refine-sweeps", "1", "--json", "--out",
                          str(out)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1]), out


def test_the_final_check_sees_every_rk4_step():
    t, v = _constant(ROAD, CAR, rc.kmh_to_ms(30.0))
    fin, tr = drive(ROAD, CAR, t, v, LIMITS)
    dt = min(1e-3, ROAD.spacing / float(np.max(v)))
    assert fin["rk4_steps"] == math.ceil(t[-1] / dt - 1e-9)
    assert tr["t"].size == fin["rk4_steps"] + 1


def test_a_tyre_load_touching_zero_for_one_step_fails_the_final_check():
    """Between a speed whose pass never lifts a tyre and one whose pass does, bisection finds
    a pass whose load is 0 for one or two RK4 steps only: it must fail."""

    def touched(kmh):
        fin, tr = drive(ROAD, CAR, *_constant(ROAD, CAR, rc.kmh_to_ms(kmh)), LIMITS)
        return int(np.count_nonzero(np.min(tr["load_ratio"], axis=1) <= 0.0)), fin

    lo, hi = 20.0, 50.0
    assert touched(lo)[0] == 0 and touched(hi)[0] > 2
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        n, fin = touched(mid)
        if 1 <= n <= 2:
            break
        lo, hi = (mid, hi) if n == 0 else (lo, mid)
    assert 1 <= n <= 2, (lo, hi)
    assert not fin["checks"]["tyre_load"] and not fin["all_constraints_hold"]
    assert fin["constraints"]["tyre_load"]["value"] == 0.0


def test_the_refinement_lowers_j_and_keeps_every_constraint(small_plan):
    obj, _ = small_plan
    ref = obj["refinement"]
    assert ref["accepted"], ref
    assert ref["refined"]["cost_J"] < ref["grid_plan"]["cost_J"]
    assert obj["final"]["cost_J"] == pytest.approx(ref["refined"]["cost_J"], rel=1e-12)
    assert obj["final"]["all_constraints_hold"]


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_the_exports_re_check_exactly(small_plan):
    obj, out = small_plan
    head, pc = _read(out / "plan.csv")
    assert head == ["s_m", "v_kmh", "t_s", "a_x"]
    _, st = _read(out / "speed_table.csv")
    np.testing.assert_array_equal(st[:, 0], pc[:, 2])  # full rate: every sample of the plan
    assert st[-1, 0] == pytest.approx(obj["final"]["time_s"], rel=1e-12)
    # the finite differences of the file hold the jerk limit (not rounded away from it)
    t, v = pc[:, 2], rc.kmh_to_ms(pc[:, 1])
    jerk = np.gradient(np.gradient(v, t), t)
    assert np.max(np.abs(jerk)) <= LIMITS.jerk_max * (1 + 1e-6)
    assert pc[-1, 0] == pytest.approx(ROAD.end + CAR.wheelbase, abs=1e-6)
    # re-driven, the table gives the plan's J and reaches the road's end
    fin, _ = drive(ROAD, CAR, st[:, 0], rc.kmh_to_ms(st[:, 1]), LIMITS)
    assert fin["cost_J"] == pytest.approx(obj["final"]["cost_J"], rel=1e-9)
    assert fin["checks"]["road_covered"]


def test_evaluate_of_the_plans_table_gives_the_plans_j(small_plan, capfd):
    obj, out = small_plan
    code, stdout, err = run(["plan", "--vehicle", "passenger-car", "--road", ROAD_TEXT,
                             "--evaluate", str(out / "speed_table.csv"), "--json"], capfd)
    assert code == 0, err
    import json

    ev = json.loads(stdout.strip().splitlines()[-1])
    assert ev["cost_J"] == pytest.approx(obj["final"]["cost_J"], rel=1e-9)
    assert ev["all_constraints_hold"]


def test_evaluate_reports_every_constraint_with_its_value_and_limit(tmp_path, capfd):
    t, v = _constant(ROAD, CAR, rc.kmh_to_ms(50.0))
    table = tmp_path / "limit.csv"
    table.write_text("t_s,v_kmh\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in
                                             zip(t, rc.ms_to_kmh(v), strict=True)))
    code, output, err = run(["plan", "--vehicle", "passenger-car", "--road", ROAD_TEXT,
                             "--evaluate", str(table)], capfd)  # fmt: skip
    assert code == 0, err
    fin, _ = drive(ROAD, CAR, t, v, LIMITS)
    assert f"J {fin['cost_J']!r}" in output
    for name, c in fin["constraints"].items():
        line = next(ln for ln in output.splitlines() if ln.split()[:1] == [name])
        assert ("pass" if c["ok"] else "FAIL") in line and f"{c['limit']:.6g}" in line
        assert f"{c['value']:.6g}" in line
    assert "tyre_load          FAIL" in output
    assert "all constraints hold: False" in output


@pytest.mark.parametrize("text, hint", [
    ("t,v\n0,30\n1,30\n", "no t_s and v_kmh"),
    ("t_s,v_kmh\n0,30\n1,x\n", "bad row 3"),
    ("t_s,v_kmh\n0.5,30\n1,30\n", "start at 0"),
    ("t_s,v_kmh\n0,30\n1,-2\n", "> 0"),
    ("t_s,v_kmh\n0,30\n", "at least 2 rows"),
    ("", "empty"),
])  # fmt: skip
def test_a_bad_table_is_one_line_and_exit_2(text, hint, tmp_path, capfd):
    table = tmp_path / "bad.csv"
    table.write_text(text)
    code, out, err = run(["plan", "--road", ROAD_TEXT, "--evaluate", str(table)], capfd)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and hint in lines[0], err


def test_the_comparison_rows_start_where_the_plan_starts():
    v0 = rc.kmh_to_ms(20.0)
    t, v = _constant(ROAD, CAR, rc.kmh_to_ms(50.0), v0, LIMITS.a_max, LIMITS.jerk_max)
    assert v[0] == v0 and v[-1] == pytest.approx(rc.kmh_to_ms(50.0), rel=1e-12)
    a = np.gradient(v, t)
    assert np.max(a) <= LIMITS.a_max * (1 + 1e-6)
    assert np.max(np.abs(np.gradient(a, t))) <= LIMITS.jerk_max * (1 + 1e-6)
    assert decelerate_recipe(ROAD, CAR, rc.kmh_to_ms(50.0), v0, 2.0, v_start=v0)[1][0] == v0
    fake = {"final": drive(ROAD, CAR, t, v, LIMITS)[0]}
    rows = compare(ROAD, CAR, fake, LIMITS, v_start=20.0)
    fin, _ = drive(ROAD, CAR, t, v, LIMITS)
    assert rows[1]["time_s"] == pytest.approx(fin["time_s"], rel=1e-12)
    free = compare(ROAD, CAR, fake, LIMITS)
    assert free[1]["time_s"] < rows[1]["time_s"] - 0.5


def test_a_jerk_limited_change_is_exact():
    ph = Phases(0.0, 10.0)
    ph.change(5.0, 2.0, 2.5)
    # braking 5 m/s at 2 m/s^2 with 0.8 s ramps: 0.8 + 1.7 + 0.8 s
    assert ph.t == pytest.approx(3.3, rel=1e-12)
    t, v = dip_profile([[40.0, 45.0, 5.0, 2.0, 1.0, 10.0]], None, 0.0, 100.0, 10.0, 2.0, 2.5,
                       2.5)  # fmt: skip
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    assert np.interp(40.0, s, v) == pytest.approx(5.0, abs=1e-3)
    assert np.interp(45.0, s, v) == pytest.approx(5.0, abs=1e-3)
    assert s[-1] == pytest.approx(100.0, abs=1e-3)
    a = np.gradient(v, t)
    assert np.min(a) >= -2.0 * (1 + 1e-6) and np.max(a) <= 1.0 * (1 + 1e-6)


def test_a_grid_too_coarse_for_the_limit_is_refined_not_blamed_on_the_limit():
    """With 1.25 m stretches, a 1.25 km/h step at 50 km/h needs 3.9 m/s^2: the grid, not
    --a-max 2, stops the DP; the plan goes on with the speed step halved and says so."""
    res = plan_speed(ROAD, CAR, LIMITS, PlanGrid(1.25, 1.25), v_start_kmh=50.0, check=False)
    assert res["grid"]["dv_kmh"] == 0.625
    assert "--dv 1.25" in res["grid_note"] and "planned with --dv 0.625" in res["grid_note"]


def test_a_limit_that_forbids_any_profile_is_named_as_the_cause():
    from ridechaos.plan import NoAdmissiblePlan

    with pytest.raises(NoAdmissiblePlan, match="the grid is not the cause"):
        plan_speed(ROAD, CAR, PlanLimits(v_max_kmh=50.0, a_max=0.05), PlanGrid(5.0, 2.5),
                   v_start_kmh=50.0, check=False)  # fmt: skip


@pytest.mark.slow
def test_no_brake_late_profile_beats_the_plan_on_the_readme_example():
    """The README's example (two Watts humps, from 50 km/h): the benchmark's search of the
    brake-late family, judged by the final check, finds no admissible profile with a lower J."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_plan_optimal.py"
    spec = importlib.util.spec_from_file_location("bench_plan_optimal", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    road = R.preset("watts", count=2, spacing=60, run_in=100)
    res = plan_speed(road, CAR, LIMITS, v_start_kmh=50.0)
    assert res["refinement"]["accepted"] and res["final"]["all_constraints_hold"]
    (j_best, _), n = bench.search(road, LIMITS, rc.kmh_to_ms(50.0))
    assert n > 500 and np.isfinite(j_best)
    assert res["final"]["cost_J"] <= j_best
