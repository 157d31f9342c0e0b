"""A route through a Lanelet2 map as a road the car drives: the lanelets' centrelines joined
end to end, the speed bumps in place as hump shapes of the road library, and the route's plane
geometry (x, y, heading) for a trajectory."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridechaos.maps._lanelet import LaneletMap, MapError


@dataclass(frozen=True, eq=False)
class Route:
    """``lanelets`` in driving order; ``s0`` (K,) the route coordinate where each starts;
    ``xy`` (N, 2) and ``s`` (N,) the joined centreline; ``bumps`` the map's bumps on the route,
    each with its route coordinate (``route_s_m``) and shape; ``road`` the road profile (flat
    but for the bumps, the front axle at ``s = 0`` at the route's start); ``speed_limit_kmh``
    (K,) each lanelet's limit (None where it has none)."""

    lanelets: tuple[str, ...]
    s0: np.ndarray
    s: np.ndarray
    xy: np.ndarray
    bumps: tuple[dict, ...]
    road: object
    speed_limit_kmh: tuple

    @property
    def length_m(self) -> float:
        return float(self.s[-1])

    def pose(self, s_m):
        """``(x, y, yaw)`` on the centreline at route coordinates ``s_m`` (m, rad), the heading
        of the segment each falls in."""
        s_m = np.clip(np.asarray(s_m, dtype=float), 0.0, self.length_m)
        x = np.interp(s_m, self.s, self.xy[:, 0])
        y = np.interp(s_m, self.s, self.xy[:, 1])
        seg = np.clip(np.searchsorted(self.s, s_m, side="right") - 1, 0, self.s.size - 2)
        d = self.xy[seg + 1] - self.xy[seg]
        return x, y, np.arctan2(d[..., 1], d[..., 0])

    def speed_limit_at(self, s_m) -> np.ndarray:
        """The lanelet's speed limit at route coordinates ``s_m`` (km/h; inf where none)."""
        k = np.clip(np.searchsorted(self.s0, np.asarray(s_m, dtype=float), side="right") - 1,
                    0, len(self.lanelets) - 1)  # fmt: skip
        lim = np.array([math.inf if v is None else v for v in self.speed_limit_kmh])
        return lim[k]


def route(the_map: LaneletMap, lanelets: list[str] | None = None, *, shape: str = "circular",
          run_out: float = 30.0) -> Route:  # fmt: skip
    """The route through ``lanelets`` (default: the map's lanelets when they form one chain,
    :meth:`LaneletMap.chain`), with each bump on it as a ``shape`` hump (its own ``shape`` tag
    first) of its height and length at its place, and ``run_out`` m of flat road after the
    route's end (the rear axle must leave the last bump)."""
    from ridechaos.road import RoadProfile, hump_shape

    path = the_map.path
    if lanelets is None:
        lanelets = the_map.chain()
        if lanelets is None:
            raise MapError(path, "route", "the map's lanelets do not form one chain; name the "
                           "lanelets to drive, in order")  # fmt: skip
    lanelets = [str(x) for x in lanelets]
    if not lanelets:
        raise MapError(path, "route", "no lanelet to drive")
    for lid in lanelets:
        if lid not in the_map.lanelets:
            raise MapError(path, f"lanelet {lid}", "is not in the map")
    pts, first = [], []
    n = 0
    for i, lid in enumerate(lanelets):
        c = np.asarray(the_map.lanelets[lid].centreline, dtype=float)
        if i > 0:
            gap = float(np.hypot(*(c[0] - pts[-1][-1])))
            if gap > 0.5:
                raise MapError(path, f"lanelet {lid}", f"does not start where lanelet "
                               f"{lanelets[i - 1]} ends ({gap:.2f} m apart; at most 0.5 m)")  # fmt: skip
            if gap < 1e-9:  # the shared end point once
                first.append(n - 1)
                c = c[1:]
            else:
                first.append(n)
        else:
            first.append(0)
        pts.append(c)
        n += len(c)
    xy = np.vstack(pts)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    s0 = s[np.array(first)]
    on = []
    for b in the_map.bumps:
        if b.lanelet in lanelets:
            k = lanelets.index(b.lanelet)
            on.append({"id": b.id, "lanelet": b.lanelet, "route_s_m": float(s0[k] + b.s_m),
                       "length_m": b.length_m, "height_m": b.height_m,
                       "shape": b.shape or shape, "slow_down_speed_kmh": b.slow_down_speed_kmh,
                       "speed_limit_kmh": b.speed_limit_kmh})  # fmt: skip
    on.sort(key=lambda b: b["route_s_m"])
    merged = []  # a bump across two lanelets of the route is one hump
    for b in on:
        if merged and merged[-1]["id"] == b["id"]:
            m = merged[-1]
            m["length_m"] = b["route_s_m"] + b["length_m"] - m["route_s_m"]
            continue
        merged.append(dict(b))
    knots_s, knots_z = [np.array([0.0])], [np.array([0.0])]
    for b in merged:
        try:
            hs, hz = hump_shape(b["shape"], b["height_m"], b["length_m"])
        except ValueError as exc:
            raise MapError(path, f"bump {b['id']}", str(exc)) from None
        hs = hs + b["route_s_m"]
        if hs[0] <= knots_s[-1][-1] + 1e-9:
            if hs[0] < knots_s[-1][-1] - 1e-9:
                raise MapError(path, f"bump {b['id']}", "overlaps the bump before it on the route")
            hs, hz = hs[1:], hz[1:]
        knots_s.append(hs)
        knots_z.append(hz)
    end = max(float(s[-1]), float(knots_s[-1][-1])) + float(run_out)
    knots_s.append(np.array([end]))
    knots_z.append(np.array([0.0]))
    road = RoadProfile(np.concatenate(knots_s), np.concatenate(knots_z), 0.0,
                       name=f"route through {len(lanelets)} lanelet(s), {len(merged)} bump(s)")  # fmt: skip
    limits = tuple(the_map.lanelets[lid].speed_limit_kmh for lid in lanelets)
    return Route(tuple(lanelets), s0, s, xy, tuple(merged), road, limits)
