"""The hump field's linear pieces and corners, as Numba functions the kernels call."""

import math

import numpy as np

from ridechaos._numba import CONTRACT, nb


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _profile_piece(s, road):
    n = int(road[1])
    xs = road[2:2 + n]
    zs = road[2 + n:2 + 2 * n]
    i = np.searchsorted(xs, s, side="right") - 1
    if i < 0:
        return zs[0], 0.0, s
    if i >= n - 1:
        return zs[n - 1], 0.0, s
    return zs[i], (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), xs[i]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _profile_corner(s, road, tol):
    """Every knot of a profile is a corner (kind 1: no section event)."""
    n = int(road[1])
    xs = road[2:2 + n]
    j = np.searchsorted(xs, s + tol, side="right")
    if j >= n:
        return math.inf, -1
    return xs[j], 1


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _periodic_piece(s, road):
    """A periodic profile ``(-2, n_periods, L_p, n, s..., z...)``: flat outside its periods."""
    nh, lp, n = road[1], road[2], int(road[3])
    k = math.floor(s / lp)
    if k < 0 or (nh >= 0 and k >= nh):
        return 0.0, 0.0, s
    xs = road[4:4 + n]
    zs = road[4 + n:4 + 2 * n]
    base = k * lp
    i = np.searchsorted(xs, s - base, side="right") - 1
    i = min(max(i, 0), n - 2)
    return zs[i], (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), base + xs[i]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _periodic_corner(s, road, tol):
    """The next knot of a periodic profile beyond ``s + tol``; kind 0 at a period's start (a
    section event, as a hump's start), 1 elsewhere."""
    nh, lp, n = road[1], road[2], int(road[3])
    xs = road[4:4 + n]
    x = s + tol
    k = math.floor(x / lp)
    if k < 0:
        return 0.0, 0
    if nh >= 0 and k >= nh:
        return math.inf, -1
    base = k * lp
    j = np.searchsorted(xs, x - base, side="right")
    if j >= n - 1:  # the period's end is the next period's start
        if nh >= 0 and k + 1 >= nh:
            return base + lp, 1
        return base + lp, 0
    return base + xs[j], 0 if j == 0 else 1


@nb.njit(fastmath=CONTRACT, cache=True)
def road_piece(s, road):
    """The linear road piece under road coordinate ``s``.

    Returns ``(z0, slope, s0)``: on the piece, ``z(x) = z0 + slope * (x - s0)``. A point on a
    corner belongs to the piece that starts there. ``road`` is ``HumpField.pack()`` or
    ``RoadProfile.pack()`` (first entry -1).
    """
    if road[0] == -2.0:
        return _periodic_piece(s, road)
    if road[0] < 0.0:
        return _profile_piece(s, road)
    h, s1, a, lp, nh = road[0], road[1], road[2], road[3], road[4]
    k = math.floor(s / lp)
    if k < 0 or (nh >= 0 and k >= nh):
        return 0.0, 0.0, s
    base = k * lp
    r = s - base
    if r < a:
        return 0.0, h / a, base
    if r < s1 - a:
        return h, 0.0, base + a
    if r < s1:
        return h, -h / a, base + s1 - a
    return 0.0, 0.0, base + s1


@nb.njit(fastmath=CONTRACT, cache=True)
def next_corner(s, road, tol):
    """The first corner of the road beyond ``s + tol``: ``(position, kind)``.

    ``kind`` is 0 at a hump's start, 1 at the top of its ramp, 2 at the start of its fall,
    3 at its end; ``(inf, -1)`` when no corner lies ahead.
    """
    if road[0] == -2.0:
        return _periodic_corner(s, road, tol)
    if road[0] < 0.0:
        return _profile_corner(s, road, tol)
    _, s1, a, lp, nh = road[0], road[1], road[2], road[3], road[4]
    x = s + tol
    k = math.floor(x / lp)
    if k < 0:
        k = 0
    while True:
        if nh >= 0 and k >= nh:
            return math.inf, -1
        base = k * lp
        if base > x:
            return base, 0
        if base + a > x:
            return base + a, 1
        if base + s1 - a > x:
            return base + s1 - a, 2
        if base + s1 > x:
            return base + s1, 3
        k += 1
