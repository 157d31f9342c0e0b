"""Basin sampling: the binomial interval, one attractor where there is one, and a slow
transient near a fold that a longer run resolves."""

import json
import subprocess
import sys

import numpy as np
import pytest

import ridechaos as rc
from ridechaos.analysis import basins, wilson_interval


def test_wilson_interval_known_values():
    # (k, n) -> the Wilson 95 % interval, computed by hand from the score formula
    lo, hi = wilson_interval(0, 64)
    assert lo == 0.0 and hi == pytest.approx(3.8415 / (64 + 3.8415), rel=1e-4)
    lo, hi = wilson_interval(32, 64)
    assert (lo + hi) / 2 == pytest.approx(0.5, abs=1e-12)
    z2 = 1.96**2
    want = 2 * 1.96 * np.sqrt(0.25 / 64 + z2 / (4 * 64**2)) / (1 + z2 / 64)
    assert hi - lo == pytest.approx(want, rel=1e-3)
    assert wilson_interval(64, 64)[1] == 1.0


def test_one_attractor_at_the_papers_speed_and_the_seed_reproduces_it():
    v = rc.kmh_to_ms(54.2)
    r = basins(v, rc.Vehicle(), rc.HumpField(), rc.Numerics(), samples=64, seed=3)
    assert len(r["attractors"]) == 1
    a = r["attractors"][0]
    assert a["n"] == 1 and a["count"] == 64 and a["stable"] and a["max_modulus"] < 1
    assert a["interval"][0] > 0.94
    # the attractor is the continuation's orbit
    orb = rc.analysis.halfcar_orbit(v)
    np.testing.assert_allclose(a["point"], orb.point, rtol=0, atol=1e-10)
    again = basins(v, rc.Vehicle(), rc.HumpField(), rc.Numerics(), samples=64, seed=3)
    assert np.array_equal(again["starts"], r["starts"])
    other = basins(v, rc.Vehicle(), rc.HumpField(), rc.Numerics(), samples=64, seed=4)
    assert not np.array_equal(other["starts"], r["starts"])


@pytest.mark.slow  # 12-23 s; in the slow stage to keep the default suite near 5 minutes
def test_near_a_fold_60_s_leaves_runs_unsettled_and_240_s_settles_them_all():
    """25 km/h, 70.5 mm humps, just past the fold on the branch's left flank: after 60 s a
    third of the runs still drift (the fold's ghost slows them), not a second attractor; after
    240 s every run is on the one stable period-1 orbit."""
    v = rc.kmh_to_ms(25.0)
    road = rc.HumpField(h=0.0705)
    box = tuple(2 * b for b in rc.analysis._basins.DEFAULT_BOX)
    short = basins(v, rc.Vehicle(), road, rc.Numerics(transient=60.0), samples=128, box=box)
    assert short["others"]["not periodic"]["count"] > 10
    long = basins(v, rc.Vehicle(), road, rc.Numerics(transient=240.0), samples=128, box=box)
    assert len(long["attractors"]) == 1 and long["attractors"][0]["count"] == 128
    assert long["attractors"][0]["stable"]


@pytest.mark.slow
def test_basins_command(tmp_path):
    res = subprocess.run([sys.executable, "-m", "ridechaos", "basins", "--speed", "40",
                          "--samples", "32", "--json", "--out", str(tmp_path / "b")],
                         capture_output=True, text=True, check=True)  # fmt: skip
    obj = json.loads(res.stdout)
    assert obj["samples"] == 32 and obj["attractors"][0]["count"] == 32
    assert (tmp_path / "b" / "basins.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "ridechaos", "basins", "--speed", "0"],
                         capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
