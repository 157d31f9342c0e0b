#!/usr/bin/env python3
"""Write a Lanelet2 OSM map as Autoware's tools write it: a chain of lanelets along a gently
curving road, with speed bumps (``type=speed_bump`` area ways with ``height``, each referred to
by a ``regulatory_element`` relation of subtype ``speed_bump`` that its lanelet carries).

    python benchmarks/lanelet_map.py OUT.osm --length 10000 --bumps 50 [--seed 0]
    python benchmarks/lanelet_map.py OUT.osm --length 100000 --bumps 1000

Nodes carry both ``local_x``/``local_y`` (metres, Autoware's local frame) and ``lat``/``lon``
(a local tangent plane about 35.68 N, 139.77 E). Bump heights are drawn from 0.03-0.12 m, their
lengths from 0.3-6 m, their shapes from the road library's hump shapes (trapezoids below
1.5 m, flat tops from 4 m), a quarter of them tagged
with ``slow_down_speed``; lanelets are 50 m long with a ``speed_limit`` of 30-50 km/h. The map
is reproducible from its seed.
"""

from __future__ import annotations

import argparse
import math
import random
from xml.sax.saxutils import quoteattr

LAT0, LON0 = 35.68, 139.77
R_EARTH = 6378137.0
LANE_WIDTH = 3.5
SHAPES = ("trapezoid", "circular", "cosine", "parabolic", "flat-top")


def _latlon(x: float, y: float) -> tuple[float, float]:
    lat = LAT0 + math.degrees(y / R_EARTH)
    lon = LON0 + math.degrees(x / (R_EARTH * math.cos(math.radians(LAT0))))
    return lat, lon


def _centre(s: float, length: float) -> tuple[float, float, float]:
    """Point and heading at arc length ``s`` of a road that bends gently (radius 400 m) in its
    middle third."""
    a, b, r = length / 3, 2 * length / 3, 400.0
    if s <= a:
        return s, 0.0, 0.0
    if s <= b:
        th = (s - a) / r
        return a + r * math.sin(th), r * (1 - math.cos(th)), th
    th = (b - a) / r
    x0, y0 = a + r * math.sin(th), r * (1 - math.cos(th))
    return x0 + (s - b) * math.cos(th), y0 + (s - b) * math.sin(th), th


def build(length: float, n_bumps: int, seed: int = 0, lanelet_length: float = 50.0) -> str:
    rng = random.Random(seed)
    nodes: list[str] = []
    ways: list[str] = []
    relations: list[str] = []
    ids = iter(range(1, 10**9))

    def node(x: float, y: float) -> int:
        i = next(ids)
        lat, lon = _latlon(x, y)
        nodes.append(f'  <node id="{i}" lat="{lat:.11f}" lon="{lon:.11f}">\n'
                     f'    <tag k="local_x" v="{x:.4f}"/>\n    <tag k="local_y" v="{y:.4f}"/>\n'
                     f'    <tag k="ele" v="0.0"/>\n  </node>')  # fmt: skip
        return i

    def way(refs: list[int], tags: dict) -> int:
        i = next(ids)
        body = "".join(f'    <nd ref="{r}"/>\n' for r in refs)
        body += "".join(f"    <tag k={quoteattr(k)} v={quoteattr(str(v))}/>\n" for k, v in tags.items())
        ways.append(f'  <way id="{i}">\n{body}  </way>')
        return i

    n_lane = max(1, int(math.ceil(length / lanelet_length)))
    step = 5.0
    left_prev = right_prev = None
    lanelet_ids = []
    lanelet_regs: list[list[int]] = [[] for _ in range(n_lane)]
    bounds = []
    for k in range(n_lane):
        s0, s1 = k * lanelet_length, min(length, (k + 1) * lanelet_length)
        m = max(2, int(round((s1 - s0) / step)) + 1)
        left, right = [], []
        for j in range(m):
            s = s0 + (s1 - s0) * j / (m - 1)
            x, y, th = _centre(s, length)
            nx, ny = -math.sin(th), math.cos(th)
            if j == 0 and left_prev is not None:
                left.append(left_prev)
                right.append(right_prev)
                continue
            left.append(node(x + nx * LANE_WIDTH / 2, y + ny * LANE_WIDTH / 2))
            right.append(node(x - nx * LANE_WIDTH / 2, y - ny * LANE_WIDTH / 2))
        left_prev, right_prev = left[-1], right[-1]
        bounds.append((way(left, {"type": "line_thin", "subtype": "solid"}),
                       way(right, {"type": "line_thin", "subtype": "solid"})))  # fmt: skip
    # bumps, evenly spread with jitter, away from lanelet ends
    for b in range(n_bumps):
        s = (b + 0.5) * length / n_bumps + rng.uniform(-0.2, 0.2) * length / max(n_bumps, 1)
        k = min(n_lane - 1, int(s // lanelet_length))
        s = min(max(s, k * lanelet_length + 8.0), (k + 1) * lanelet_length - 14.0)
        blen = rng.choice((0.3, 0.5, 1.0, 2.0, 3.7, 4.8, 6.0))
        height = round(rng.uniform(0.03, 0.12), 3)
        corners = []
        for ds, side in ((0.0, 1), (blen, 1), (blen, -1), (0.0, -1)):
            x, y, th = _centre(s + ds, length)
            nx, ny = -math.sin(th), math.cos(th)
            half = side * (LANE_WIDTH / 2 + 0.2)
            corners.append(node(x + nx * half, y + ny * half))
        # short bumps are speed bumps (trapezoids), long ones humps; tables only from 4 m
        shape = ("trapezoid" if blen < 1.5 else
                 rng.choice(SHAPES[1:] if blen >= 4.0 else SHAPES[1:4]))  # fmt: skip
        tags = {"type": "speed_bump", "area": "yes", "height": f"{height}", "shape": shape}
        if rng.random() < 0.25:
            tags["slow_down_speed"] = str(rng.choice((10, 15, 20)))
        bump = way([*corners, corners[0]], tags)
        reg = next(ids)
        relations.append(f'  <relation id="{reg}">\n    <member type="way" role="refers" ref="{bump}"/>\n'
                         '    <tag k="type" v="regulatory_element"/>\n'
                         '    <tag k="subtype" v="speed_bump"/>\n  </relation>')  # fmt: skip
        lanelet_regs[k].append(reg)
    for k, (lb, rb) in enumerate(bounds):
        i = next(ids)
        lanelet_ids.append(i)
        members = (f'    <member type="way" role="left" ref="{lb}"/>\n'
                   f'    <member type="way" role="right" ref="{rb}"/>\n')  # fmt: skip
        members += "".join(f'    <member type="relation" role="regulatory_element" ref="{r}"/>\n'
                           for r in lanelet_regs[k])  # fmt: skip
        limit = rng.choice((30, 40, 50))
        relations.append(f'  <relation id="{i}">\n{members}    <tag k="type" v="lanelet"/>\n'
                         '    <tag k="subtype" v="road"/>\n    <tag k="location" v="urban"/>\n'
                         f'    <tag k="one_way" v="yes"/>\n    <tag k="speed_limit" v="{limit}"/>\n'
                         '  </relation>')  # fmt: skip
    return ("<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\" generator=\"ridechaos\">\n"
            + "\n".join(nodes + ways + relations) + "\n</osm>\n")  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--length", type=float, default=10000.0, help="route length [m]")
    ap.add_argument("--bumps", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    if not (a.length >= 100 and a.bumps >= 0 and a.length / max(a.bumps, 1) >= 25):
        ap.error("need --length >= 100 m and at least 25 m of road per bump")
    with open(a.out, "w", encoding="utf-8") as fh:
        fh.write(build(a.length, a.bumps, a.seed))
    print(f"wrote {a.out}: {a.length:g} m, {a.bumps} bumps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
