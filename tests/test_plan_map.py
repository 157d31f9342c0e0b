"""``ridechaos plan --map``: a route through a Lanelet2 map planned, and its trajectory."""

from __future__ import annotations

import csv
import json

import numpy as np
from test_bumps_cli import _map

from ridechaos.cli import main


def test_plan_over_a_map_writes_a_trajectory_that_is_the_plan(tmp_path, capsys):
    src = _map(tmp_path / "m.osm", bumps=((40.0, 3.7, 0.075, "circular"),), limit=40)
    out = tmp_path / "p"
    rc = main(["plan", "--map", str(src), "--vehicle", "passenger-car", "--limits", "autoware",
               "--no-refine", "--no-compare", "--ds", "5", "--v-start", "30", "--out", str(out),
               "--json"])  # fmt: skip
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    res = json.loads(cap.out)
    assert res["route"]["v_max_kmh"] == 40 and res["limits_preset"] == "autoware"
    assert [b["route_s_m"] for b in res["route"]["bumps"]] == [40.0]
    with open(out / "plan.csv") as fh:
        plan = np.array([[float(x) for x in r] for r in list(csv.reader(fh))[1:]])
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time_from_start_s", "s_m", "x_m", "y_m", "yaw_rad",
                       "longitudinal_velocity_mps", "acceleration_mps2"]  # fmt: skip
    tr = np.array([[float(x) for x in r] for r in rows[1:]])
    # plan.csv: s_m, v_kmh, t_s, a_x; the trajectory's times, positions and speeds are the plan's
    np.testing.assert_array_equal(tr[:, 0], plan[:, 2] - plan[0, 2])
    np.testing.assert_array_equal(tr[:, 1], plan[:, 0])
    np.testing.assert_allclose(tr[:, 5] * 3.6, plan[:, 1], rtol=1e-15)
    np.testing.assert_allclose(tr[:, 2], np.minimum(plan[:, 0], 80.0), atol=1e-9)  # along x
    assert np.max(np.abs(tr[:, 6])) <= 1.0 + 1e-6  # autoware's normal acceleration limit
    assert np.max(tr[:, 5]) * 3.6 <= 40 + 1e-9


def test_plan_map_refusals(tmp_path, capsys):
    src = _map(tmp_path / "m.osm", bumps=((40.0, 3.7, 0.075, None),))
    for argv, words in ((["--map", str(src), "--road", "watts"], "not both"),
                        (["--lanelets", "1"], "needs --map"),
                        (["--map", str(src), "--lanelets", "999"], "is not in the map"),
                        (["--map", str(tmp_path / "nope.osm")], "nope.osm")):  # fmt: skip
        rc = main(["plan", *argv, "--no-files"])
        err = capsys.readouterr().err
        assert rc == 2 and words in err and len(err.strip().splitlines()) == 1, (argv, err)
