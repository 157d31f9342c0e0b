"""``ridechaos bumps MAP.osm``: a map the test writes, its crossing speeds against ``ride``, the
stacks' files, and the refusals."""

from __future__ import annotations

import json

import pytest

from ridechaos.cli import main


def _map(path, bumps=((20.0, 0.5, 0.05, "trapezoid"), (50.0, 3.7, 0.075, None)), limit=40):
    """One straight lanelet along x from 0 to 80 m (3.5 m wide) with rectangular bump polygons
    at ``(start, length, height, shape)``, in Autoware's local frame."""
    nodes, ways, rels = [], [], []
    ids = iter(range(1, 10**6))

    def node(x, y):
        i = next(ids)
        nodes.append(f'<node id="{i}" lat="0" lon="0"><tag k="local_x" v="{x}"/>'
                     f'<tag k="local_y" v="{y}"/></node>')  # fmt: skip
        return i

    def way(refs, tags):
        i = next(ids)
        ways.append(f'<way id="{i}">' + "".join(f'<nd ref="{r}"/>' for r in refs)
                    + "".join(f'<tag k="{k}" v="{v}"/>' for k, v in tags.items()) + "</way>")
        return i

    left = way([node(x, 1.75) for x in range(0, 81, 10)], {"type": "line_thin"})
    right = way([node(x, -1.75) for x in range(0, 81, 10)], {"type": "line_thin"})
    regs = []
    for s, length, h, shape in bumps:
        c = [node(s, 2.0), node(s + length, 2.0), node(s + length, -2.0), node(s, -2.0)]
        tags = {"type": "speed_bump", "area": "yes", "height": h}
        if shape:
            tags["shape"] = shape
        b = way([*c, c[0]], tags)
        r = next(ids)
        rels.append(f'<relation id="{r}"><member type="way" role="refers" ref="{b}"/>'
                    '<tag k="type" v="regulatory_element"/><tag k="subtype" v="speed_bump"/>'
                    "</relation>")  # fmt: skip
        regs.append(r)
    lane = next(ids)
    rels.append(f'<relation id="{lane}"><member type="way" role="left" ref="{left}"/>'
                f'<member type="way" role="right" ref="{right}"/>'
                + "".join(f'<member type="relation" role="regulatory_element" ref="{r}"/>' for r in regs)
                + f'<tag k="type" v="lanelet"/><tag k="speed_limit" v="{limit}"/></relation>')  # fmt: skip
    path.write_text("<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\">\n"
                    + "\n".join(nodes + ways + rels) + "\n</osm>\n")  # fmt: skip
    return path


def _run(argv, capsys):
    rc = main(argv)
    return rc, capsys.readouterr()


def test_bumps_speeds_files_and_the_map_written_back(tmp_path, capsys):
    """Each bump's speed is ``ride``'s verdict: ``ride`` at that speed over the same bump gives the
    same figures, within the limits; the written map carries those speeds as slow_down_speed and
    is otherwise the input's bumps; Autoware's and Apollo's files are written."""
    src = _map(tmp_path / "town.osm")
    before = src.read_bytes()
    out = tmp_path / "out"
    rc, cap = _run(["bumps", str(src), "--vehicle", "passenger-car", "--out", str(out), "--json"], capsys)
    assert rc == 0, cap.err
    res = json.loads(cap.out)
    assert src.read_bytes() == before
    rows = res["bumps"]
    assert [r["lanelet"] for r in rows] == [rows[0]["lanelet"]] * 2
    assert [round(r["s_m"], 6) for r in rows] == [20.0, 50.0]
    assert [round(r["length_m"], 6) for r in rows] == [0.5, 3.7]
    assert [r["shape"] for r in rows] == ["trapezoid", "circular"]  # the tag, else --shape
    for r in rows:
        assert r["speed_kmh"] is not None and r["speed_kmh"] <= 40
        # Autoware's line at its defaults: 2.78 m/s at 0.05 m down to 1.39 m/s at 0.30 m
        line = 3.6 * (2.78 - (r["height_m"] - 0.05) / 0.25 * (2.78 - 1.39))
        assert r["autoware_kmh"] == pytest.approx(line, rel=1e-9)
        assert r["apollo_kmh"] == pytest.approx(16.09344)
    short = rows[0]
    rc, cap = _run(["ride", "--road", "humps:shape=trapezoid,height=0.05,length=0.5",
                    "--speeds", f"{short['speed_kmh']:g}", "--vehicle", "passenger-car", "--json",
                    "--no-files"], capsys)  # fmt: skip
    assert rc == 0, cap.err
    ride = json.loads(cap.out)["speeds"][0]
    for key, value in short["figures"].items():
        if isinstance(value, float) and key != "record_s":  # the recorded span: within a sample
            assert ride[key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
    assert ride["peak_body_acceleration_g"] <= 0.5 and ride["mtvv_seat"] <= 0.8
    assert ride["min_load_ratio_front"] > 0 and ride["min_load_ratio_rear"] > 0
    names = {p.name for p in out.iterdir()}
    assert {"bumps.json", "bumps.csv", "bumps.png", "speed_bump.param.yaml", "apollo.flags",
            "town.speeds.osm"} <= names  # fmt: skip
    assert "speed_calculation" in (out / "speed_bump.param.yaml").read_text()
    assert (out / "apollo.flags").read_text().startswith("--speed_bump_speed_limit=")
    from ridechaos.maps import read_lanelet_map

    again = read_lanelet_map(out / "town.speeds.osm")
    assert [b.slow_down_speed_kmh for b in again.bumps] == [r["speed_kmh"] for r in rows]
    assert [(b.s_m, b.length_m, b.height_m) for b in again.bumps] == [
        (b.s_m, b.length_m, b.height_m) for b in read_lanelet_map(src).bumps]


@pytest.mark.parametrize("args, words", [
    (["--shape", "hexagon"], "unknown hump shape"),
    (["--resolution", "0"], "--resolution"),
    (["--default-height", "-1"], "--default-height"),
])  # fmt: skip
def test_bad_options_are_one_line_and_exit_2(tmp_path, capsys, args, words):
    src = _map(tmp_path / "m.osm", bumps=((20.0, 0.5, 0.05, None),))
    rc, cap = _run(["bumps", str(src), "--no-files", *args], capsys)
    assert rc == 2 and words in cap.err and len(cap.err.strip().splitlines()) == 1, cap.err


def test_bad_maps_are_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.osm"
    bad.write_text("<osm><node id='1'></osm>")
    rc, cap = _run(["bumps", str(bad), "--no-files"], capsys)
    assert rc == 2 and len(cap.err.strip().splitlines()) == 1 and "bad.osm" in cap.err, cap.err
    empty = _map(tmp_path / "empty.osm", bumps=())
    rc, cap = _run(["bumps", str(empty), "--no-files"], capsys)
    assert rc == 2 and "no speed bump" in cap.err, cap.err
    rc, cap = _run(["bumps", str(tmp_path / "missing.osm"), "--no-files"], capsys)
    assert rc == 2 and "missing.osm" in cap.err, cap.err
