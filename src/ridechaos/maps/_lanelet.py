"""Lanelet2 OSM maps as Autoware writes them: lanelets, their centrelines and the speed bumps on
them.

Read with the standard library's ``xml.etree.ElementTree``; see ``docs/maps.md`` for what is
read, the frame, the centreline and the errors.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from ridechaos.maps import _geometry, _projection

# two lanelets follow each other when one's centreline ends this close to the other's start (m)
CHAIN_TOLERANCE = 0.5


class MapError(ValueError):
    """A map that cannot be read: one line naming the file, the element and the reason."""

    def __init__(self, path, where: str, reason: str):
        self.path, self.where, self.reason = str(path), where, reason
        text = f"{self.path}: {where}: {reason}" if where else f"{self.path}: {reason}"
        super().__init__(" ".join(text.split()))


@dataclass(frozen=True)
class MapBump:
    """One speed bump where it crosses one lanelet.

    ``s_m`` is the arc length along the lanelet's centreline to where the centreline first
    enters the bump's polygon (0 when the lanelet starts inside it); ``length_m`` is the length
    of centreline inside the polygon (m). ``slow_down_speed_kmh`` and ``speed_limit_kmh`` are as
    the map gives them (km/h); ``shape`` is the bump way's ``shape`` tag (a ridechaos hump
    shape), else None.
    """

    id: str
    regulatory_element: str
    lanelet: str
    s_m: float
    length_m: float
    height_m: float
    shape: str | None
    slow_down_speed_kmh: float | None
    speed_limit_kmh: float | None


@dataclass(frozen=True)
class Lanelet:
    """A lanelet: its centreline ``(N, 2)`` (m, in the map's frame, in driving order: the left
    bound's direction), its length (m), its ``speed_limit`` (km/h) or None, the ids of the
    regulatory elements it carries and of its left and right bounds."""

    id: str
    centreline: np.ndarray = field(repr=False)
    length_m: float
    speed_limit_kmh: float | None
    regulatory_elements: tuple[str, ...]
    left: str
    right: str


@dataclass(frozen=True)
class LaneletMap:
    """A map's lanelets (by id, in file order) and its speed bumps (one per bump and lanelet it
    crosses, in lanelet order, then along the lanelet). ``frame`` is ``"local"`` (the nodes'
    ``local_x`` / ``local_y``) or the projection used for ``lat`` / ``lon``."""

    path: str
    lanelets: dict[str, Lanelet]
    bumps: list[MapBump]
    frame: str

    def chain(self) -> list[str] | None:
        """The lanelets' ids in driving order when they form one chain, each lanelet's
        centreline ending within ``CHAIN_TOLERANCE`` (0.5 m) of the next one's start; None when
        they do not (a branch, a merge, a gap, a ring, or no lanelets)."""
        ids = list(self.lanelets)
        if not ids:
            return None
        if len(ids) == 1:
            return ids
        from scipy.spatial import cKDTree

        starts = np.array([self.lanelets[i].centreline[0] for i in ids])
        ends = np.array([self.lanelets[i].centreline[-1] for i in ids])
        near = cKDTree(starts).query_ball_point(ends, CHAIN_TOLERANCE)
        successor: dict[int, int] = {}
        n_pred = [0] * len(ids)
        for a, bs in enumerate(near):
            bs = [b for b in bs if b != a]
            if len(bs) > 1:
                return None
            if bs:
                successor[a] = bs[0]
                n_pred[bs[0]] += 1
        if max(n_pred) > 1:
            return None
        first = [k for k in range(len(ids)) if n_pred[k] == 0]
        if len(first) != 1:
            return None
        order = [first[0]]
        while order[-1] in successor and len(order) <= len(ids):
            order.append(successor[order[-1]])
        return [ids[k] for k in order] if len(order) == len(ids) else None


def _tags(elem) -> dict[str, str]:
    return {t.get("k"): t.get("v", "") for t in elem.findall("tag") if t.get("k") is not None}


def _number(path, where: str, key: str, text: str, positive: bool = True) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise MapError(path, where, f"{key}={text!r} is not a number") from None
    if not math.isfinite(value) or (positive and value <= 0):
        raise MapError(path, where, f"{key}={text!r} must be a finite number > 0")
    return value


class _Osm:
    """The file's nodes, ways and relations by id, with their tags."""

    def __init__(self, path):
        self.path = str(path)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as exc:
            line, col = exc.position
            reason = str(exc).split(":")[0]
            raise MapError(path, "", f"malformed XML at line {line}, column {col + 1}: "
                                     f"{reason}") from None  # fmt: skip
        except OSError as exc:
            raise MapError(path, "", f"cannot read the file: {exc.strerror or exc}") from None
        if root.tag != "osm":
            raise MapError(path, "", f"not an OSM file: its root element is <{root.tag}>, not <osm>")
        self.nodes = {e.get("id"): e for e in root.iter("node")}
        self.ways = {e.get("id"): ([nd.get("ref") for nd in e.findall("nd")], _tags(e))
                     for e in root.iter("way")}  # fmt: skip
        self.relations = {e.get("id"): ([(m.get("type"), m.get("ref"), m.get("role"))
                                         for m in e.findall("member")], _tags(e))
                          for e in root.iter("relation")}  # fmt: skip

    def positions(self, origin) -> tuple[dict[str, np.ndarray], str]:
        """Every node's position (m) and the frame's name: ``local_x`` / ``local_y`` when every
        node has them, else ``lat`` / ``lon`` through the tangent plane at ``origin`` (default:
        the first node)."""
        local, geo = {}, {}
        for nid, e in self.nodes.items():
            tags = _tags(e)
            where = f"node {nid}"
            if "local_x" in tags and "local_y" in tags:
                local[nid] = (_number(self.path, where, "local_x", tags["local_x"], False),
                              _number(self.path, where, "local_y", tags["local_y"], False))  # fmt: skip
            if e.get("lat") is not None and e.get("lon") is not None:
                lat = _number(self.path, where, "lat", e.get("lat"), False)
                lon = _number(self.path, where, "lon", e.get("lon"), False)
                if not (-90 <= lat <= 90 and -180 <= lon <= 360):
                    raise MapError(self.path, where, f"lat={lat:g}, lon={lon:g} is not a place on Earth")
                geo[nid] = (lat, lon)
            if nid not in local and nid not in geo:
                raise MapError(self.path, where, "has neither local_x/local_y tags nor lat/lon")
        ids = list(self.nodes)
        if len(local) == len(ids):
            return {n: np.array(local[n]) for n in ids}, "local"
        for nid in ids:
            if nid not in geo:
                lacking = next(n for n in ids if n not in local)
                raise MapError(self.path, f"node {nid}", f"has local_x/local_y but no lat/lon, while "
                               f"node {lacking} has no local_x/local_y: the map mixes frames")  # fmt: skip
        if origin is None:
            origin = geo[ids[0]] if ids else (0.0, 0.0)
        else:
            origin = (float(origin[0]), float(origin[1]))
            if not (math.isfinite(origin[0]) and math.isfinite(origin[1]) and -90 <= origin[0] <= 90):
                raise ValueError(f"origin must be (lat, lon) in degrees, got {origin!r}")
        lat, lon = np.array([geo[n] for n in ids]).T if ids else (np.zeros(0), np.zeros(0))
        xy = _projection.enu(lat, lon, origin)
        return dict(zip(ids, xy, strict=True)), _projection.describe(origin)


def _polyline(osm: _Osm, pos, way: str, owner: str) -> np.ndarray:
    if way not in osm.ways:
        raise MapError(osm.path, owner, f"refers to way {way}, which is not in the map")
    refs, _ = osm.ways[way]
    for ref in refs:
        if ref not in pos:
            raise MapError(osm.path, f"way {way}", f"refers to node {ref}, which is not in the map"
                           + (f" (way {way} is used by {owner})" if owner else ""))  # fmt: skip
    return np.array([pos[r] for r in refs]).reshape(-1, 2)


def _lanelet(osm: _Osm, pos, lid: str) -> Lanelet:
    members, tags = osm.relations[lid]
    where = f"lanelet {lid}"
    bounds = {}
    for role in ("left", "right"):
        ways = [(kind, ref) for kind, ref, r in members if r == role]
        if len(ways) != 1:
            raise MapError(osm.path, where, f"has {len(ways)} {role} bounds, not one")
        if ways[0][0] != "way":
            raise MapError(osm.path, where, f"its {role} bound is {ways[0][0]} {ways[0][1]}, not a way")
        ways = [ways[0][1]]
        bounds[role] = ways[0]
        line = _polyline(osm, pos, ways[0], where)
        if len(line) < 2 or _geometry.arc_length(line)[-1] <= 0:
            raise MapError(osm.path, where, f"its {role} bound, way {ways[0]}, has no length")
        bounds[role + "_xy"] = line
    regs = []
    for kind, ref, role in members:
        if role == "regulatory_element":
            if kind != "relation" or ref not in osm.relations:
                raise MapError(osm.path, where, f"refers to regulatory element {ref}, which is not in "
                                                f"the map")  # fmt: skip
            regs.append(ref)
    limit = tags.get("speed_limit")
    centre = _geometry.centreline(bounds["left_xy"], bounds["right_xy"])
    centre.setflags(write=False)
    return Lanelet(
        id=lid, centreline=centre, length_m=float(_geometry.arc_length(centre)[-1]),
        speed_limit_kmh=None if limit is None else _number(osm.path, where, "speed_limit", limit),
        regulatory_elements=tuple(regs), left=bounds["left"], right=bounds["right"])  # fmt: skip


def _bump_polygon(osm: _Osm, pos, way: str, where: str) -> np.ndarray:
    refs, tags = osm.ways[way]
    xy = _polyline(osm, pos, way, "")
    closed = len(refs) > 1 and refs[0] == refs[-1]
    if closed:
        xy = xy[:-1]  # the repeated first node
    elif tags.get("area") != "yes":
        raise MapError(osm.path, where, "is not closed: it has no area=yes tag and does not end at "
                                        "its first node")  # fmt: skip
    if len(set(refs)) < 3:
        raise MapError(osm.path, where, f"is not a closed polygon: {len(set(refs))} distinct nodes, "
                                        f"at least 3 needed")  # fmt: skip
    return xy


def _bump_tags(osm: _Osm, way: str, where: str, default_height):
    from ridechaos.road import SHAPES

    _, tags = osm.ways[way]
    if "height" in tags:
        height = _number(osm.path, where, "height", tags["height"])
    elif default_height is not None:
        height = float(default_height)
    else:
        raise MapError(osm.path, where, "has no height tag (Autoware would take 0.5 m); tag it, "
                                        "or pass default_height")  # fmt: skip
    shape = tags.get("shape")
    if shape is not None and shape not in SHAPES:
        raise MapError(osm.path, where, f"shape={shape!r} is not a hump shape; allowed: "
                                        f"{', '.join(SHAPES)}")  # fmt: skip
    speed = tags.get("slow_down_speed")
    speed = None if speed is None else _number(osm.path, where, "slow_down_speed", speed)
    return height, shape, speed


def _speed_bump_way(osm: _Osm, rid: str) -> str:
    members, _ = osm.relations[rid]
    where = f"regulatory element {rid} (speed_bump)"
    refers = [(kind, ref) for kind, ref, role in members if role == "refers"]
    if len(refers) != 1:
        listed = ", ".join(f"{k} {r}" for k, r in refers)
        what = f"{len(refers)} elements ({listed})" if refers else "no speed bump"
        raise MapError(osm.path, where, f"refers to {what}; a speed bump element refers to exactly one "
                                        f"bump polygon")  # fmt: skip
    kind, ref = refers[0]
    if kind != "way" or ref not in osm.ways:
        raise MapError(osm.path, where, f"refers to {kind} {ref}, which is not a way in the map")
    btype = osm.ways[ref][1].get("type")
    if btype != "speed_bump":
        raise MapError(osm.path, where, f"refers to way {ref}, which is not a speed bump "
                                        f"(type={btype!r})")  # fmt: skip
    return ref


def read_lanelet_map(path: str | os.PathLike, *, default_height: float | None = None,
                     origin: tuple[float, float] | None = None) -> LaneletMap:  # fmt: skip
    """read_lanelet_map(path, *, default_height=None, origin=None) -> LaneletMap

    Read a Lanelet2 OSM map: its lanelets (``type=lanelet`` relations) and the speed bumps on them
    (``type=regulatory_element, subtype=speed_bump`` relations each referring to one bump way,
    ``type=speed_bump``, with ``height`` in m and optionally ``slow_down_speed`` in km/h and
    ``shape``).

    Parameters
    ----------
    path : str or path-like
        The ``.osm`` file.
    default_height : float, optional
        The height (m) of a bump way without a ``height`` tag; by default such a bump is an error.
    origin : (float, float), optional
        ``(lat, lon)`` (degrees) of the tangent plane's origin when the nodes are placed by
        ``lat`` / ``lon``; default: the file's first node. Ignored when every node has
        ``local_x`` / ``local_y``.

    Raises
    ------
    MapError
        One line naming the element: malformed XML, a missing way or node, a node with no
        position, a bump without (or with a bad) height, an unknown shape, an open bump polygon,
        a speed bump element without exactly one bump, a bump that crosses no lanelet.
    """
    if default_height is not None:
        h = float(default_height)
        if not (math.isfinite(h) and h > 0):
            raise ValueError(f"default_height must be a finite number > 0 m, got {default_height!r}")
    osm = _Osm(path)
    pos, frame = osm.positions(origin)
    lanelets = {rid: _lanelet(osm, pos, rid) for rid, (_, tags) in osm.relations.items()
                if tags.get("type") == "lanelet"}  # fmt: skip
    order = {lid: k for k, lid in enumerate(lanelets)}
    bumps = []
    for rid, (_, tags) in osm.relations.items():
        if tags.get("type") != "regulatory_element" or tags.get("subtype") != "speed_bump":
            continue
        way = _speed_bump_way(osm, rid)
        where = f"speed bump way {way} (regulatory element {rid})"
        polygon = _bump_polygon(osm, pos, way, where)
        height, shape, speed = _bump_tags(osm, way, where, default_height)
        carriers = [lid for lid, ll in lanelets.items() if rid in ll.regulatory_elements]
        if not carriers:
            raise MapError(osm.path, where, "crosses no lanelet: no lanelet refers to the regulatory "
                                            "element")  # fmt: skip
        found = []
        for lid in carriers:
            pieces = _geometry.inside_pieces(lanelets[lid].centreline, polygon)
            if pieces:
                found.append(MapBump(
                    id=way, regulatory_element=rid, lanelet=lid, s_m=float(pieces[0][0]),
                    length_m=float(sum(b - a for a, b in pieces)), height_m=height, shape=shape,
                    slow_down_speed_kmh=speed, speed_limit_kmh=lanelets[lid].speed_limit_kmh))  # fmt: skip
        if not found:
            raise MapError(osm.path, where, f"crosses no lanelet: its polygon meets the centreline of "
                                            f"none of the lanelets that refer to it "
                                            f"({', '.join(carriers)})")  # fmt: skip
        bumps.extend(found)
    bumps.sort(key=lambda b: (order[b.lanelet], b.s_m))
    return LaneletMap(path=str(path), lanelets=lanelets, bumps=bumps, frame=frame)
