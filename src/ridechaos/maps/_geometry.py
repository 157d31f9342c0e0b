"""Plane geometry of lanelets: arc length, the centreline from two bounds, a polyline's part
inside a polygon."""

from __future__ import annotations

import math

import numpy as np

# the centreline's sample spacing along the longer bound (m): fine enough that cutting the
# bounds' corners changes a curved centreline's length by far less than a millimetre
CENTRELINE_SPACING = 0.25


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length (m) at each vertex of a polyline ``(n, 2)``; shape ``(n,)``."""
    seg = np.hypot(*np.diff(points, axis=0).T)
    return np.concatenate([[0.0], np.cumsum(seg)])


def resample(points: np.ndarray, n: int) -> np.ndarray:
    """``n`` points at equal fractions of a polyline's arc length, both ends included."""
    s = arc_length(points)
    t = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(t, s, points[:, 0]), np.interp(t, s, points[:, 1])])


def align(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """``right`` turned round when it runs against ``left`` (its start nearer left's end)."""
    same = np.hypot(*(left[0] - right[0])) + np.hypot(*(left[-1] - right[-1]))
    crossed = np.hypot(*(left[0] - right[-1])) + np.hypot(*(left[-1] - right[0]))
    return right[::-1] if crossed < same else right


def centreline(left: np.ndarray, right: np.ndarray,
               spacing: float = CENTRELINE_SPACING) -> np.ndarray:  # fmt: skip
    """The centreline of a lanelet from its bounds ``(n, 2)`` and ``(m, 2)`` (m).

    Both bounds are resampled by arc length to the same number of points, ``max(n, m,
    ceil(L / spacing) + 1)`` with ``L`` the longer bound's length, and the pairs averaged: the
    point at a fraction ``f`` of the left bound's length and the one at ``f`` of the right's.
    """
    length = max(arc_length(left)[-1], arc_length(right)[-1])
    # a length within a rounding error (or a projection's 1e-6) of a whole number of spacings
    # gets no extra point
    k = max(len(left), len(right), math.ceil(length / spacing * (1 - 1e-6)) + 1)
    return 0.5 * (resample(left, k) + resample(align(left, right), k))


def inside(point, polygon: np.ndarray) -> bool:
    """Whether ``point`` lies inside ``polygon`` (vertices ``(n, 2)``, implicitly closed), by the
    even-odd rule."""
    x, y = point
    xs, ys = polygon[:, 0], polygon[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    spans = (ys > y) != (yn > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = xs + (y - ys) * (xn - xs) / (yn - ys)
    return bool(np.count_nonzero(spans & (x < xc)) % 2)


def _crossings(a, b, polygon: np.ndarray) -> list[float]:
    """Parameters ``t`` in ``[0, 1]`` where the segment ``a + t (b - a)`` meets the polygon's
    edges."""
    p, q = polygon, np.roll(polygon, -1, axis=0)
    d = b - a
    e = q - p
    den = d[0] * e[:, 1] - d[1] * e[:, 0]
    w = p - a
    ok = np.abs(den) > 1e-15
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
        u = (w[:, 0] * d[1] - w[:, 1] * d[0]) / den
    hit = ok & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return sorted(float(v) for v in t[hit])


def inside_pieces(line: np.ndarray, polygon: np.ndarray) -> list[tuple[float, float]]:
    """The arc-length intervals ``(s_in, s_out)`` (m) of the polyline ``line`` that lie inside
    ``polygon``, in order, touching intervals merged.

    Each segment is cut where it crosses a polygon edge; a piece between two cuts is inside
    when its midpoint is.
    """
    s = arc_length(line)
    pieces: list[tuple[float, float]] = []
    for i in range(len(line) - 1):
        a, b = line[i], line[i + 1]
        seg = s[i + 1] - s[i]
        if seg == 0:
            continue
        cuts = [0.0, *_crossings(a, b, polygon), 1.0]
        for ta, tb in zip(cuts[:-1], cuts[1:], strict=True):
            if tb - ta <= 1e-12 or not inside(a + 0.5 * (ta + tb) * (b - a), polygon):
                continue
            s0, s1 = s[i] + ta * seg, s[i] + tb * seg
            if pieces and s0 - pieces[-1][1] <= 1e-9:
                pieces[-1] = (pieces[-1][0], s1)
            else:
                pieces.append((s0, s1))
    return pieces
