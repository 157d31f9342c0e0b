"""``ridechaos road`` and ``ridechaos ride``: files, JSON, round trips and bad input."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import ridechaos as rc
from ridechaos import road as R
from ridechaos.comfort._road import ride_over_road


def _cli(*args, check=True):
    return subprocess.run([sys.executable, "-m", "ridechaos", *args], capture_output=True,
                          text=True, check=check)  # fmt: skip


def test_road_writes_a_profile_that_reads_back_as_the_same_road(tmp_path):
    out = tmp_path / "r"
    obj = json.loads(_cli("road", "uk-sinusoidal:count=2,spacing=30", "--json", "--out",
                          str(out)).stdout)  # fmt: skip
    assert obj["max_height_m"] == pytest.approx(0.075)
    # the cosine crest's curvature 2 pi^2 H / L^2 sets a point follower's lift-off speed
    kappa = 2 * np.pi**2 * 0.075 / 3.7**2
    assert obj["point_follower_lift_off_kmh"] == pytest.approx(3.6 * np.sqrt(9.81 / kappa),
                                                               rel=1e-3)  # fmt: skip
    with open(out / "road.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["s_m", "z_m"]
    back = R.from_csv(str(out / "road.csv"))
    want = R.preset("uk-sinusoidal", count=2, spacing=30)
    assert np.array_equal(back.s, want.s) and np.array_equal(back.z, want.z)
    assert (out / "road.png").stat().st_size > 10_000


def test_road_with_an_envelope_writes_both_profiles(tmp_path):
    out = tmp_path / "e"
    obj = json.loads(_cli("road", "rumble-strip", "--envelope", "tandem", "--json", "--out",
                          str(out)).stdout)  # fmt: skip
    assert obj["envelope"] == "tandem"
    assert 0 < obj["max_height_m"] < 0.010  # 10 mm bars, felt lower by a real tyre
    assert (out / "road_point.csv").is_file()


def test_ride_json_is_the_library_and_speeds_are_the_grid(tmp_path):
    res = _cli("ride", "--road", "uk-round-top", "--from", "10", "--to", "30", "--step", "10",
               "--json", "--out", str(tmp_path / "o"))  # fmt: skip
    obj = json.loads(res.stdout)
    speeds = [r["speed_kmh"] for r in obj["speeds"]]
    assert speeds == [10.0, 20.0, 30.0]
    _, rows = ride_over_road(R.preset("uk-round-top"), rc.kmh_to_ms(np.array(speeds)))
    for got, want in zip(obj["speeds"], rows, strict=True):
        assert got["status"] == want["status"] == "ok"
        assert got["vdv_seat"] == want["vdv_seat"]
        assert got["min_load_ratio_rear"] == want["min_load_ratio_rear"]
    # a faster pass over a round-top hump is harder on the body and the tyres
    assert obj["speeds"][0]["vdv_seat"] < obj["speeds"][2]["vdv_seat"]
    assert obj["speeds"][0]["min_load_ratio_rear"] > obj["speeds"][2]["min_load_ratio_rear"]
    for name in ("ride.nc", "ride.csv", "ride.json", "ride.png", "road.png"):
        assert (tmp_path / "o" / name).is_file(), name


def test_ride_counts_stop_contacts_for_the_passenger_car():
    """Over a tall cosine hump the passenger car rides onto its stops at 10 km/h: contact time
    and a share of free travel above 1; the paper's car has no stops to touch."""
    road = R.humps("cosine", 0.2, 3.0, count=1, run_in=2.0, run_out=2.0)
    car = rc.vehicle_preset("passenger-car")
    _, rows = ride_over_road(road, [rc.kmh_to_ms(10.0)], car)
    r = rows[0]
    assert r["stop_contact_s_front"] > 0 and r["travel_share_front"] > 1.0
    _, rows = ride_over_road(road, [rc.kmh_to_ms(10.0)], rc.Vehicle())
    assert rows[0]["stop_contact_s_front"] == 0.0 and rows[0]["travel_share_front"] is None


def test_ride_over_a_csv_road_and_an_iso_road(tmp_path):
    f = tmp_path / "bump.csv"
    f.write_text("s_m,z_m\n0,0\n5,0\n5.5,0.04\n6,0\n20,0\n")
    obj = json.loads(_cli("ride", "--road", str(f), "--speeds", "15,25", "--json",
                          "--no-files").stdout)  # fmt: skip
    assert [r["status"] for r in obj["speeds"]] == ["ok", "ok"]
    obj = json.loads(_cli("ride", "--road", "iso8608:D,length=100,seed=2", "--speeds", "60",
                          "--json", "--no-files").stdout)  # fmt: skip
    assert obj["speeds"][0]["a_w_seat"] > 0.1
    assert obj["configuration"]["road"]["recipe"]["road_class"] == "D"


@pytest.mark.parametrize("args, hint", [
    (["ride", "--road", "nosuch"], "--road"),
    (["ride", "--speeds", "10,x"], "--speeds"),
    (["ride", "--speeds", "-5"], "--speeds"),
    (["ride", "--record-rate", "1"], "--record-rate"),
    (["ride", "--road", "iso8608:C,length=20"], "--road"),
    (["ride", "--road", "uk-round-top:colour=red"], "--road"),
    (["road", "iso8608:Q"], "ROAD"),
    (["road", "humps:shape=square"], "ROAD"),
    (["road", "/no/such/file.csv"], "ROAD"),
])  # fmt: skip
def test_bad_road_input_is_one_line_and_exit_2(args, hint, tmp_path):
    res = _cli(*args, "--out", str(tmp_path / "x"), check=False)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and hint in lines[0], res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "x").exists()


def test_road_summary_rms_is_over_distance(tmp_path):
    """One 100 mm x 3.7 m circular hump on 53.7 m of road: the r.m.s. over distance, not over
    the knots (which cluster on the hump)."""
    obj = json.loads(_cli("road", "watts", "--json", "--no-files").stdout)
    road = R.preset("watts")
    s = np.linspace(road.s[0], road.end, 2_000_001)
    want = np.sqrt(np.mean(road.height(s) ** 2))
    assert obj["rms_m"] == pytest.approx(want, rel=1e-4)
