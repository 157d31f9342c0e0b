"""A route through a Lanelet2 map as a road: the centrelines joined, the bumps in place."""

from __future__ import annotations

import numpy as np
import pytest
from test_bumps_cli import _map

from ridechaos.maps import MapError, read_lanelet_map, route


def _two_lanelets(path, gap=0.0):
    """Two straight lanelets along x (0-80 m, then 80-140 m, the second shifted by ``gap``), a
    3.7 m circular hump at 50 m on the first and a 0.5 m trapezoid at 100 m on the second."""
    _map(path, bumps=((50.0, 3.7, 0.075, "circular"),))
    text = path.read_text()
    first = _map(path.with_name("b.osm"), bumps=((20.0, 0.5, 0.05, "trapezoid"),), limit=30).read_text()
    # the second map's elements, renumbered and moved 80 m along x, appended to the first
    import re

    def shift(m):
        return f'id="{int(m.group(1)) + 1000}"'

    body = first.split('<osm version="0.6">\n', 1)[1].rsplit("</osm>", 1)[0]
    body = re.sub(r'id="(\d+)"', shift, body)
    body = re.sub(r'ref="(\d+)"', lambda m: f'ref="{int(m.group(1)) + 1000}"', body)
    body = re.sub(r'k="local_x" v="([-\d.]+)"', lambda m: f'k="local_x" v="{float(m.group(1)) + 80}"', body)
    body = re.sub(r'k="local_y" v="([-\d.]+)"', lambda m: f'k="local_y" v="{float(m.group(1)) + gap}"', body)
    path.write_text(text.rsplit("</osm>", 1)[0] + body + "</osm>\n")
    return path


def test_route_joins_the_lanelets_and_places_the_bumps(tmp_path):
    m = read_lanelet_map(_two_lanelets(tmp_path / "r.osm"))
    r = route(m)
    assert r.length_m == pytest.approx(160.0)
    assert [b["route_s_m"] for b in r.bumps] == pytest.approx([50.0, 100.0])
    assert [b["shape"] for b in r.bumps] == ["circular", "trapezoid"]
    # the road is flat but for the humps, each of its height and length at its place
    s = np.linspace(0, r.road.end, 20001)
    z = np.interp(s, r.road.s, r.road.z)
    up = s[z > 1e-9]
    assert up.min() == pytest.approx(50.0, abs=0.01) and up.max() == pytest.approx(100.5, abs=0.01)
    assert z.max() == pytest.approx(0.075, abs=1e-6)
    assert np.all(z[(s > 53.71) & (s < 99.99)] == 0)
    x, y, yaw = r.pose([0.0, 79.0, 120.0])
    np.testing.assert_allclose(x, [0.0, 79.0, 120.0], atol=1e-9)
    np.testing.assert_allclose(yaw, 0.0, atol=1e-12)
    assert list(r.speed_limit_at([10.0, 90.0])) == [40.0, 30.0]


def test_route_refusals(tmp_path):
    m = read_lanelet_map(_two_lanelets(tmp_path / "g.osm", gap=2.0))
    with pytest.raises(MapError, match="do not form one chain"):
        route(m)
    ids = sorted(m.lanelets, key=lambda i: m.lanelets[i].centreline[0, 0])
    with pytest.raises(MapError, match="does not start where"):
        route(m, ids)
    with pytest.raises(MapError, match="is not in the map"):
        route(m, ["999999"])


def test_trajectory_along_the_route(tmp_path):
    from ridechaos.maps import TRAJECTORY_FIELDS, trajectory, write_trajectory_csv

    r = route(read_lanelet_map(_two_lanelets(tmp_path / "r.osm")))
    t = np.linspace(0.0, 10.0, 1001)
    v = 5.0 + 0.5 * t  # m/s, a = 0.5 m/s^2: s = 5 t + t^2 / 4
    tr = trajectory(r, t, v)
    np.testing.assert_allclose(tr["s_m"], 5 * t + t**2 / 4, atol=1e-9)
    np.testing.assert_allclose(tr["acceleration_mps2"], 0.5, atol=1e-9)
    np.testing.assert_allclose(tr["x_m"], np.minimum(tr["s_m"], 160.0), atol=1e-9)
    path = write_trajectory_csv(tmp_path / "trajectory.csv", tr)
    rows = path.read_text().splitlines()
    assert rows[0].split(",") == list(TRAJECTORY_FIELDS) and len(rows) == 1002
    back = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(back[:, 5], v)  # exact: shortest round-trip floats
