"""Lanelet2 maps: bumps located on straight and curved lanelets, local and lat/lon frames in
agreement, every refusal, the written copy, the chain of lanelets.

The maps are written here by a small generator, in the layout Autoware's map tools write.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from ridechaos.maps import MapError, read_lanelet_map, write_with_speeds

# WGS84, for the generator's own inverse projection (east/north to lat/lon through ECEF)
A, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)
TOKYO = (35.6812, 139.7671)


def _to_geodetic(east, north, origin):
    """lat/lon of the point ``(east, north)`` of the tangent plane at ``origin``: the plane
    point in Earth-centred coordinates, then a fixed-point iteration for the latitude."""
    p0, q0 = np.radians(origin)
    n0 = A / math.sqrt(1 - E2 * math.sin(p0) ** 2)
    c0 = np.array([n0 * math.cos(p0) * math.cos(q0), n0 * math.cos(p0) * math.sin(q0),
                   n0 * (1 - E2) * math.sin(p0)])  # fmt: skip
    e_hat = np.array([-math.sin(q0), math.cos(q0), 0.0])
    n_hat = np.array([-math.sin(p0) * math.cos(q0), -math.sin(p0) * math.sin(q0), math.cos(p0)])
    x, y, z = c0 + east * e_hat + north * n_hat
    lon = math.atan2(y, x)
    r = math.hypot(x, y)
    lat = math.atan2(z, r * (1 - E2))
    for _ in range(10):
        n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
        h = r / math.cos(lat) - n
        lat = math.atan2(z, r * (1 - E2 * n / (n + h)))
    return math.degrees(lat), math.degrees(lon)


class Osm:
    """A map under construction: nodes at local coordinates (m), ways, relations."""

    def __init__(self):
        self.nodes, self.ways, self.relations = {}, {}, {}
        self.next_id = 1

    def _id(self):
        self.next_id += 1
        return str(self.next_id - 1)

    def node(self, x, y):
        i = self._id()
        self.nodes[i] = (float(x), float(y))
        return i

    def way(self, refs, **tags):
        i = self._id()
        self.ways[i] = (list(refs), tags)
        return i

    def relation(self, members, **tags):
        i = self._id()
        self.relations[i] = (list(members), tags)
        return i

    def line(self, points, **tags):
        return self.way([self.node(x, y) for x, y in points], **tags)

    def lanelet(self, left, right, speed_limit=None, regs=()):
        """A lanelet from two bound ways; ``regs``: regulatory element ids it carries."""
        tags = dict(type="lanelet", subtype="road", speed_limit=speed_limit)
        members = [("way", left, "left"), ("way", right, "right")]
        members += [("relation", r, "regulatory_element") for r in regs]
        return self.relation(members, **{k: v for k, v in tags.items() if v is not None})

    def bump(self, polygon, closed_by="area", **tags):
        """A bump polygon way and its speed_bump regulatory element; ``(way, element)``."""
        refs = [self.node(x, y) for x, y in polygon]
        if closed_by == "repeat":
            refs.append(refs[0])
        extra = {"area": "yes"} if closed_by == "area" else {}
        way = self.way(refs, type="speed_bump", **extra, **tags)
        return way, self.relation([("way", way, "refers")], type="regulatory_element",
                                  subtype="speed_bump")  # fmt: skip

    def text(self, frame="local", origin=TOKYO, shift=(0.0, 0.0)):
        """The file: ``local`` (local_x/local_y tags and lat/lon, as Autoware writes) or ``geo``
        (lat/lon only); ``shift`` moves the map's nodes in the plane before projecting."""
        out = ['<?xml version="1.0" encoding="UTF-8"?>', '<osm generator="test" version="0.6">']
        for i, (x, y) in self.nodes.items():
            lat, lon = _to_geodetic(x + shift[0], y + shift[1], origin)
            out.append(f'  <node id="{i}" lat="{lat:.11f}" lon="{lon:.11f}">')
            if frame == "local":
                out.append(f'    <tag k="local_x" v="{x:.4f}"/>')
                out.append(f'    <tag k="local_y" v="{y:.4f}"/>')
            out.append('    <tag k="ele" v="0"/>')
            out.append("  </node>")
        for i, (refs, tags) in self.ways.items():
            out.append(f'  <way id="{i}">')
            out += [f'    <nd ref="{r}"/>' for r in refs]
            out += [f'    <tag k="{k}" v="{v}"/>' for k, v in tags.items()]
            out.append("  </way>")
        for i, (members, tags) in self.relations.items():
            out.append(f'  <relation id="{i}">')
            out += [f'    <member type="{t}" ref="{r}" role="{role}"/>' for t, r, role in members]
            out += [f'    <tag k="{k}" v="{v}"/>' for k, v in tags.items()]
            out.append("  </relation>")
        out.append("</osm>")
        return "\n".join(out) + "\n"

    def save(self, path, **kw):
        path.write_text(self.text(**kw))
        return path


W = 3.5  # lane width (m)


def straight(osm, x0, x1, y=0.0, step=5.0, **kw):
    """A lanelet along +x from ``x0`` to ``x1`` at ``y``; its id."""
    xs = np.linspace(x0, x1, max(2, int(round((x1 - x0) / step)) + 1))
    left = osm.line([(x, y + W / 2) for x in xs], type="line_thin")
    right = osm.line([(x, y - W / 2) for x in xs], type="line_thin")
    return osm.lanelet(left, right, **kw)


def rect(x0, x1, half_width=2.5, y=0.0):
    return [(x0, y - half_width), (x1, y - half_width), (x1, y + half_width), (x0, y + half_width)]


R, THETA0 = 20.0, -math.pi / 2  # the curved lanelet: radius, start angle (it turns left)


def curved(osm, sweep=math.pi / 2, **kw):
    """A lanelet on a circle of radius R about the origin, counter-clockwise from THETA0 over
    ``sweep``, bounds sampled every half degree; its id."""
    th = np.linspace(THETA0, THETA0 + sweep, int(round(math.degrees(sweep) * 2)) + 1)
    left = osm.line(np.column_stack([(R - W / 2) * np.cos(th), (R - W / 2) * np.sin(th)]))
    right = osm.line(np.column_stack([(R + W / 2) * np.cos(th), (R + W / 2) * np.sin(th)]))
    return osm.lanelet(left, right, **kw)


def sector(s0, length, half_width=3.0):
    """A bump polygon across the curved lanelet from arc length ``s0`` along its centreline
    over ``length``: an annular sector with radial ends."""
    th = np.linspace(THETA0 + s0 / R, THETA0 + (s0 + length) / R, 41)
    outer = np.column_stack([(R + half_width) * np.cos(th), (R + half_width) * np.sin(th)])
    inner = np.column_stack([(R - half_width) * np.cos(th), (R - half_width) * np.sin(th)])
    return [tuple(p) for p in np.vstack([outer, inner[::-1]])]


def sample_map():
    """A straight lanelet with two bumps, a lanelet after it that shares a bump with it, and a
    curved lanelet with a long bump (a speed table)."""
    osm = Osm()
    # the table's element comes first in the file, the hump first along the lanelet
    table, table_reg = osm.bump(rect(37.3, 40.2), closed_by="repeat", height="0.08",
                                slow_down_speed="15")  # fmt: skip
    hump, hump_reg = osm.bump(rect(20.0, 24.0), height="0.075", shape="circular")
    shared, shared_reg = osm.bump(rect(58.0, 61.5), height="0.05")
    curve, curve_reg = osm.bump(sector(10.0, 8.0), height="0.1", shape="flat-top")
    a = straight(osm, 0.0, 60.0, speed_limit="30", regs=(hump_reg, table_reg, shared_reg))
    b = straight(osm, 60.0, 90.0, speed_limit="40", regs=(shared_reg,))
    c = curved(osm, regs=(curve_reg,))
    ids = dict(a=a, b=b, c=c, hump=hump, hump_reg=hump_reg, table=table, shared=shared,
               curve=curve)  # fmt: skip
    return osm, ids


@pytest.fixture
def sample(tmp_path):
    osm, ids = sample_map()
    return osm.save(tmp_path / "map.osm"), ids


def _by(m, way, lanelet):
    (b,) = [b for b in m.bumps if b.id == way and b.lanelet == lanelet]
    return b


def test_straight_bumps_at_their_construction(sample):
    path, ids = sample
    m = read_lanelet_map(path)
    assert m.frame == "local"
    b = _by(m, ids["hump"], ids["a"])
    assert b.s_m == pytest.approx(20.0, abs=1e-3) and b.length_m == pytest.approx(4.0, abs=1e-3)
    assert (b.height_m, b.shape, b.slow_down_speed_kmh, b.speed_limit_kmh) == (0.075, "circular",
                                                                                None, 30.0)  # fmt: skip
    assert b.regulatory_element == ids["hump_reg"]
    # off the centreline's samples: the entry's place within its segment counts
    t = _by(m, ids["table"], ids["a"])
    assert t.s_m == pytest.approx(37.3, abs=1e-3) and t.length_m == pytest.approx(2.9, abs=1e-3)
    assert (t.height_m, t.shape, t.slow_down_speed_kmh) == (0.08, None, 15.0)
    lane = m.lanelets[ids["a"]]
    assert lane.length_m == pytest.approx(60.0, abs=1e-9) and lane.speed_limit_kmh == 30.0
    np.testing.assert_allclose(lane.centreline[[0, -1]], [[0, 0], [60, 0]], atol=1e-9)


def test_bump_across_two_lanelets_gives_one_entry_each(sample):
    path, ids = sample
    m = read_lanelet_map(path)
    first, second = _by(m, ids["shared"], ids["a"]), _by(m, ids["shared"], ids["b"])
    assert first.s_m == pytest.approx(58.0, abs=1e-3) and first.length_m == pytest.approx(2.0, abs=1e-3)
    assert second.s_m == pytest.approx(0.0, abs=1e-9) and second.length_m == pytest.approx(1.5, abs=1e-3)
    assert (first.speed_limit_kmh, second.speed_limit_kmh) == (30.0, 40.0)
    # in lanelet order, then along the lanelet
    assert [(b.lanelet, b.id) for b in m.bumps][:4] == [
        (ids["a"], ids["hump"]), (ids["a"], ids["table"]), (ids["a"], ids["shared"]),
        (ids["b"], ids["shared"])]  # fmt: skip


def test_curved_lanelet_length_along_the_curve(sample):
    path, ids = sample
    m = read_lanelet_map(path)
    lane = m.lanelets[ids["c"]]
    assert lane.length_m == pytest.approx(R * math.pi / 2, rel=1e-4)
    # the centreline is the circle of radius R, between the bounds at R -+ W/2
    np.testing.assert_allclose(np.hypot(*lane.centreline.T), R, atol=2e-3)
    b = _by(m, ids["curve"], ids["c"])
    # 8 m along the arc; its chord would be 2 R sin(0.2) = 7.947 m
    assert b.s_m == pytest.approx(10.0, abs=1e-3) and b.length_m == pytest.approx(8.0, abs=1e-3)
    assert b.shape == "flat-top"


def test_centreline_of_a_lanelet_with_a_reversed_bound(tmp_path):
    osm = Osm()
    left = osm.line([(0, 1.75), (10, 1.75), (30, 1.75)])
    right = osm.line([(30, -1.75), (0, -1.75)])  # drawn the other way, fewer points
    lid = osm.lanelet(left, right)
    m = read_lanelet_map(osm.save(tmp_path / "m.osm"))
    c = m.lanelets[lid].centreline
    np.testing.assert_allclose(c[:, 1], 0.0, atol=1e-12)
    assert c[0, 0] == 0 and c[-1, 0] == 30 and np.all(np.diff(c[:, 0]) > 0)
    assert m.lanelets[lid].length_m == pytest.approx(30.0)
    assert len(c) == 30 / 0.25 + 1  # resampled every 0.25 m of the longer bound


@pytest.mark.parametrize("lat0", [35.6812, 60.17, -33.87])
def test_local_and_latlon_frames_agree(tmp_path, lat0):
    osm, ids = sample_map()
    origin = (lat0, 24.94)
    shift = (1234.5, -2345.6)  # the map 2.6 km from the projection's origin
    local = read_lanelet_map(osm.save(tmp_path / "local.osm", origin=origin, shift=shift))
    geo_path = osm.save(tmp_path / "geo.osm", frame="geo", origin=origin, shift=shift)
    assert '<tag k="local_x"' not in geo_path.read_text()
    geo = read_lanelet_map(geo_path)
    assert geo.frame.startswith("enu") and local.frame == "local"
    assert len(geo.bumps) == len(local.bumps) == 5
    for g, loc in zip(geo.bumps, local.bumps, strict=True):
        assert (g.id, g.lanelet) == (loc.id, loc.lanelet)
        assert g.s_m == pytest.approx(loc.s_m, abs=0.01)
        assert g.length_m == pytest.approx(loc.length_m, abs=0.01)
    for lid, lane in local.lanelets.items():
        assert geo.lanelets[lid].length_m == pytest.approx(lane.length_m, abs=0.01)
    # with the projection's origin where the local frame's is, the positions agree too (the
    # first node, the default origin, is elsewhere)
    at = read_lanelet_map(osm.save(tmp_path / "at.osm", frame="geo", origin=origin), origin=origin)
    for lid, lane in local.lanelets.items():
        np.testing.assert_allclose(at.lanelets[lid].centreline, lane.centreline, atol=0.01)


def test_projection_scale_east_and_north():
    from ridechaos.maps._projection import enu

    # 0.001 degree of longitude at 60 degrees north is N cos(lat) * dlon; of latitude, M * dlat
    lat = 60.0
    s2 = math.sin(math.radians(lat)) ** 2
    n = A / math.sqrt(1 - E2 * s2)
    mer = A * (1 - E2) / (1 - E2 * s2) ** 1.5
    xy = enu([lat, lat + 0.001], [10.001, 10.0], (lat, 10.0))
    assert xy[0, 0] == pytest.approx(n * math.cos(math.radians(lat)) * math.radians(0.001), rel=1e-6)
    assert xy[1, 1] == pytest.approx(mer * math.radians(0.001), rel=1e-5)


# --- refusals ---------------------------------------------------------------------------------


def _refused(path, match, **kw):
    with pytest.raises(MapError, match=match) as info:
        read_lanelet_map(path, **kw)
    assert "\n" not in str(info.value) and str(info.value).startswith(str(path))
    return str(info.value)


def _one_bump(**tags):
    osm = Osm()
    way, reg = osm.bump(rect(20, 24), **tags)
    lane = straight(osm, 0, 60, regs=(reg,))
    return osm, way, reg, lane


def test_malformed_xml_names_line_and_column(tmp_path):
    path = tmp_path / "bad.osm"
    path.write_text('<?xml version="1.0"?>\n<osm>\n  <node id="1" lat="1" lon="2">\n</osm>\n')
    _refused(path, r"malformed XML at line 4, column 3: mismatched tag")


def test_bump_without_height(tmp_path):
    osm, way, reg, _ = _one_bump()
    path = osm.save(tmp_path / "m.osm")
    _refused(path, rf"speed bump way {way} \(regulatory element {reg}\): has no height tag "
                   r"\(Autoware would take 0.5 m\)")  # fmt: skip
    (b,) = read_lanelet_map(path, default_height=0.06).bumps
    assert b.height_m == 0.06


@pytest.mark.parametrize("height, why", [("abc", "is not a number"), ("0", "must be a finite number > 0"),
                                         ("-0.05", "must be"), ("nan", "must be")])  # fmt: skip
def test_bad_height(tmp_path, height, why):
    osm, way, _, _ = _one_bump(height=height)
    _refused(osm.save(tmp_path / "m.osm"), rf"way {way} .*height='{height}' {why}")


def test_bad_speeds(tmp_path):
    osm, way, _, _ = _one_bump(height="0.07", slow_down_speed="fast")
    _refused(osm.save(tmp_path / "m.osm"), rf"way {way} .*slow_down_speed='fast' is not a number")
    osm = Osm()
    straight(osm, 0, 10, speed_limit="-5")
    lane = list(osm.relations)[-1]
    _refused(osm.save(tmp_path / "s.osm"), rf"lanelet {lane}: speed_limit='-5' must be")


def test_bump_that_crosses_no_lanelet(tmp_path):
    osm = Osm()
    way, reg = osm.bump(rect(70, 74), height="0.07")  # beyond the lane's end at 60 m
    lane = straight(osm, 0, 60, regs=(reg,))
    _refused(osm.save(tmp_path / "m.osm"), rf"speed bump way {way} .*crosses no lanelet: .*\({lane}\)")
    osm = Osm()
    way, reg = osm.bump(rect(20, 24), height="0.07")
    straight(osm, 0, 60)  # the lanelet does not carry the element
    _refused(osm.save(tmp_path / "n.osm"), rf"speed bump way {way} .*no lanelet refers")


def test_regulatory_element_without_one_bump(tmp_path):
    osm, way, reg, _ = _one_bump(height="0.07")
    osm.relations[reg][0].clear()
    _refused(osm.save(tmp_path / "none.osm"), rf"regulatory element {reg} \(speed_bump\): refers to no "
                                              r"speed bump")  # fmt: skip
    osm, way, reg, _ = _one_bump(height="0.07")
    other = osm.line(rect(30, 31), type="speed_bump", area="yes", height="0.07")
    osm.relations[reg][0].append(("way", other, "refers"))
    _refused(osm.save(tmp_path / "two.osm"), rf"regulatory element {reg} .*refers to 2 elements "
                                             rf"\(way {way}, way {other}\)")  # fmt: skip
    osm, way, reg, _ = _one_bump(height="0.07")
    osm.ways[way][1]["type"] = "crosswalk"
    _refused(osm.save(tmp_path / "cw.osm"), rf"regulatory element {reg} .*way {way}, which is not a "
                                            r"speed bump \(type='crosswalk'\)")  # fmt: skip


def test_lanelet_bound_missing_way_or_node(tmp_path):
    osm, _, _, lane = _one_bump(height="0.07")
    members = osm.relations[lane][0]
    left = members[0][1]
    members[0] = ("way", "999", "left")
    _refused(osm.save(tmp_path / "way.osm"), rf"lanelet {lane}: refers to way 999, which is not in")
    members[0] = ("way", left, "left")
    osm.ways[left][0][2] = "888"
    _refused(osm.save(tmp_path / "node.osm"), rf"way {left}: refers to node 888, which is not in the "
                                              rf"map \(way {left} is used by lanelet {lane}\)")  # fmt: skip


def test_lanelet_bounds_and_elements(tmp_path):
    osm, _, reg, lane = _one_bump(height="0.07")
    members = osm.relations[lane][0]
    members.append(("way", members[0][1], "left"))
    _refused(osm.save(tmp_path / "two.osm"), rf"lanelet {lane}: has 2 left bounds, not one")
    members[:] = [m for m in members if m[2] != "left"]
    _refused(osm.save(tmp_path / "none.osm"), rf"lanelet {lane}: has 0 left bounds, not one")
    osm, _, reg, lane = _one_bump(height="0.07")
    members = osm.relations[lane][0]
    members[1] = ("relation", reg, "right")
    _refused(osm.save(tmp_path / "kind.osm"), rf"lanelet {lane}: its right bound is relation {reg}, not")
    osm, _, reg, lane = _one_bump(height="0.07")
    osm.relations[lane][0].append(("relation", "777", "regulatory_element"))
    _refused(osm.save(tmp_path / "reg.osm"), rf"lanelet {lane}: refers to regulatory element 777, which is")
    osm, way, reg, lane = _one_bump(height="0.07")
    osm.relations[reg][0][0] = ("way", "666", "refers")
    _refused(osm.save(tmp_path / "refers.osm"), rf"regulatory element {reg} .*refers to way 666, which is "
                                                r"not a way in the map")  # fmt: skip


def test_map_mixing_frames(tmp_path):
    osm, _, _, _ = _one_bump(height="0.07")
    # node 3 loses its local_x, node 4 its lat/lon: no frame holds both
    lines = osm.text().splitlines()
    at3 = lines.index(next(s for s in lines if s.startswith('  <node id="3"')))
    del lines[at3 + 1]  # its local_x tag
    at4 = lines.index(next(s for s in lines if s.startswith('  <node id="4"')))
    lines[at4] = '  <node id="4">'
    path = tmp_path / "m.osm"
    path.write_text("\n".join(lines))
    _refused(path, r"node 4: has local_x/local_y but no lat/lon, while node 3 has no local_x/local_y: "
                   r"the map mixes frames")  # fmt: skip


def test_node_without_position(tmp_path):
    osm, _, _, _ = _one_bump(height="0.07")
    text = osm.text(frame="geo").replace('<node id="3" lat=', '<node id="3" latitude=')
    path = tmp_path / "m.osm"
    path.write_text(text)
    _refused(path, r"node 3: has neither local_x/local_y tags nor lat/lon")


def test_unknown_shape(tmp_path):
    osm, way, _, _ = _one_bump(height="0.07", shape="square")
    msg = _refused(osm.save(tmp_path / "m.osm"), rf"way {way} .*shape='square' is not a hump shape")
    assert "circular" in msg and "flat-top" in msg


def test_bump_polygon_not_closed(tmp_path):
    osm, way, _, _ = _one_bump(height="0.07")
    del osm.ways[way][1]["area"]  # an open line: neither area=yes nor ending at its start
    _refused(osm.save(tmp_path / "open.osm"), rf"speed bump way {way} .*is not closed")
    osm, way, _, _ = _one_bump(height="0.07")
    del osm.ways[way][0][2:]
    _refused(osm.save(tmp_path / "two.osm"), rf"way {way} .*not a closed polygon: 2 distinct nodes")


# --- the written copy ---------------------------------------------------------------------------


def _elements(root):
    """Every element as (tag, attributes, tags without slow_down_speed) in document order."""
    out = []
    for e in root.iter():
        if e.tag == "tag" and e.get("k") == "slow_down_speed":
            continue
        out.append((e.tag, dict(e.attrib)))
    return out


def _speeds(root):
    return {w.get("id"): [t.get("v") for t in w.findall("tag") if t.get("k") == "slow_down_speed"]
            for w in root.iter("way")}  # fmt: skip


def test_written_copy_differs_only_by_the_speeds(sample, tmp_path):
    path, ids = sample
    dst = tmp_path / "out" / "with_speeds.osm"
    write_with_speeds(path, dst, {ids["hump"]: 15, ids["table"]: 12.5, ids["curve"]: 20.0})
    before, after = ET.parse(path).getroot(), ET.parse(dst).getroot()
    assert _elements(before) == _elements(after)
    speeds = _speeds(after)
    assert speeds[ids["hump"]] == ["15"] and speeds[ids["table"]] == ["12.5"]
    assert speeds[ids["curve"]] == ["20"] and speeds[ids["shared"]] == []
    # the text: only lines that carry the speed change, the new ones indented like their siblings
    diff = [d for d in difflib.ndiff(path.read_text().splitlines(), dst.read_text().splitlines())
            if d[:1] in "+-?"]  # fmt: skip
    assert diff and all("slow_down_speed" in d or d.startswith("?") for d in diff)
    assert '    <tag k="slow_down_speed" v="15"/>' in dst.read_text().splitlines()
    old, new = read_lanelet_map(path), read_lanelet_map(dst)
    want = {ids["hump"]: 15.0, ids["table"]: 12.5, ids["curve"]: 20.0}
    assert len(old.bumps) == len(new.bumps)
    for a, b in zip(old.bumps, new.bumps, strict=True):
        speed = want.get(a.id, a.slow_down_speed_kmh)
        assert b == dataclasses.replace(a, slow_down_speed_kmh=speed)


def test_written_copy_keeps_the_bytes(tmp_path):
    osm, way, _, _ = _one_bump(height="0.07")
    text = osm.text().replace("\n", "\r\n").replace('k="height"', "k='height'")
    src = tmp_path / "crlf.osm"
    src.write_bytes(text.encode())
    dst = tmp_path / "out.osm"
    write_with_speeds(src, dst, {way: 7.25})
    added = "\r\n    <tag k='slow_down_speed' v='7.25'/>"  # quoted like the tag before it
    assert dst.read_bytes().replace(added.encode(), b"") == src.read_bytes()


def test_writer_refusals(sample, tmp_path):
    path, ids = sample
    before = path.read_bytes()
    with pytest.raises(MapError, match="refusing to overwrite the source"):
        write_with_speeds(path, path, {ids["hump"]: 10})
    with pytest.raises(MapError, match="refusing to overwrite the source"):
        write_with_speeds(path, path.parent / "." / path.name, {ids["hump"]: 10})
    assert path.read_bytes() == before
    with pytest.raises(MapError, match=rf"way {ids['a']}: is not a speed bump way"):
        write_with_speeds(path, tmp_path / "x.osm", {ids["a"]: 10})
    with pytest.raises(MapError, match=rf"way {ids['hump']}: slow_down_speed must be .* got -3"):
        write_with_speeds(path, tmp_path / "x.osm", {ids["hump"]: -3})
    assert not (tmp_path / "x.osm").exists()


# --- the chain -------------------------------------------------------------------------------------


def test_chain_in_driving_order(tmp_path):
    osm = Osm()
    c = straight(osm, 60, 90)  # written out of order
    a = straight(osm, 0, 30.2)
    b = straight(osm, 30.4, 60)  # 0.2 m gap: within the tolerance
    m = read_lanelet_map(osm.save(tmp_path / "m.osm"))
    assert m.chain() == [a, b, c]
    osm = Osm()
    only = straight(osm, 0, 10)
    assert read_lanelet_map(osm.save(tmp_path / "one.osm")).chain() == [only]


def test_chain_none_for_gap_branch_ring(tmp_path):
    osm = Osm()
    straight(osm, 0, 30)
    straight(osm, 30.6, 60)  # 0.6 m gap
    assert read_lanelet_map(osm.save(tmp_path / "gap.osm")).chain() is None
    osm = Osm()
    straight(osm, 0, 30)
    straight(osm, 30, 60)
    straight(osm, 30, 60, y=0.2)  # a second lanelet from the same end: a branch
    assert read_lanelet_map(osm.save(tmp_path / "branch.osm")).chain() is None
    osm = Osm()
    straight(osm, 0, 30)
    straight(osm, 0, 30, y=3.5)  # side by side: two chains
    assert read_lanelet_map(osm.save(tmp_path / "two.osm")).chain() is None
    osm = Osm()
    curved(osm, sweep=math.pi)
    half = list(osm.relations)[-1]
    left, right = osm.relations[half][0][0][1], osm.relations[half][0][1][1]
    for w in (left, right):  # the other half of the circle
        refs, _ = osm.ways[w]
        osm.way([osm.node(-x, -y) for x, y in (osm.nodes[r] for r in refs)])
    ids = list(osm.ways)
    osm.lanelet(ids[-2], ids[-1])
    ring = read_lanelet_map(osm.save(tmp_path / "ring.osm"))
    assert len(ring.lanelets) == 2 and ring.chain() is None
    assert ring.lanelets[half].length_m == pytest.approx(math.pi * R, rel=1e-4)
    straight(osm, 100, 130)  # a ring and a lanelet apart: one start, but not one chain
    assert read_lanelet_map(osm.save(tmp_path / "ring2.osm")).chain() is None
    osm = Osm()
    straight(osm, 0, 30)
    straight(osm, 30, 30.3, step=0.3)
    straight(osm, 30.3, 60)  # the first lanelet's end meets two starts: ambiguous
    assert read_lanelet_map(osm.save(tmp_path / "ambiguous.osm")).chain() is None


def test_the_documented_example(tmp_path):
    """docs/maps.md: its example map reads to the bump it states."""
    from pathlib import Path

    from ridechaos.maps import MapBump

    text = (Path(__file__).resolve().parents[1] / "docs" / "maps.md").read_text()
    xml = text.split("```xml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "example.osm"
    path.write_text(xml)
    m = read_lanelet_map(path)
    (b,) = m.bumps
    assert dataclasses.replace(b, s_m=round(b.s_m, 9), length_m=round(b.length_m, 9)) == MapBump(
        id="13", regulatory_element="14", lanelet="15", s_m=10.0, length_m=4.0, height_m=0.075,
        shape="circular", slow_down_speed_kmh=None, speed_limit_kmh=30.0)  # fmt: skip
    assert m.chain() == ["15"] and m.frame == "local"
