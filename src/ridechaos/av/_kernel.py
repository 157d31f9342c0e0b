"""Constant-speed passes over many roads at once: one trajectory per (road, speed) pair.

``road_kernel`` (``integrate/_path.py``) drives many speeds over one road; a map's bumps are many
roads. This kernel runs ``integrate_one``, the same RK4 path with its steps split at every knot,
for each trajectory ``j`` over its own road, row ``road_of[j]`` of a table of packed profiles
(``RoadProfile.pack()``, padded at the end: the kernel reads a profile's knot count from it), so
that all the passes of a search run in one parallel call.
"""

import math

import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.integrate._path import STATUS_DIVERGED, STATUS_OK, integrate_one
from ridechaos.integrate._strobe import _paired
from ridechaos.model import _layout as L
from ridechaos.model._equations import (
    _newton_euler,
    forces,
    out_of_range,
    rk4_step,
    small_sin_cos,
)


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def roads_kernel(y0, p, fast, act, roads, road_of, wheelbase, start, v, t_end, dt, tol,
                 rec_every, hist_t, hist_s, hist_v, hist_y, n_hist, final, status):  # fmt: skip
    """``M`` constant-speed runs, run ``j`` at ``v[j]`` (m/s) over the profile
    ``roads[road_of[j]]`` from front-axle position ``start[j]`` (m) for ``t_end[j]`` s in steps
    ``dt[j]``, a sample every ``rec_every[j]`` steps into row ``j`` of ``hist_*``.

    ``y0`` (M, 8), ``p`` (M, N_PARAM); ``hist_t``, ``hist_s``, ``hist_v`` (M, n) and ``hist_y``
    (M, n, 8) receive the histories, ``n_hist`` (M,) their lengths, ``final`` (M, 8) the last
    states and ``status`` (M,) 0 (ok) or 1 (diverged)."""
    m_total = v.shape[0]
    for j in nb.prange(m_total):
        pj = np.empty((L.N_PARAM, 1))
        for q in range(L.N_PARAM):
            pj[q, 0] = p[j, q]
        xb = np.empty(2)
        xb[0] = 0.0
        xb[1] = t_end[j]
        cv = np.empty((1, 1))
        cv[0, 0] = v[j]
        cs = np.empty((2, 1))
        cs[0, 0] = v[j]
        cs[1, 0] = 0.0
        st_ = np.empty(0)
        sy_ = np.empty((0, L.N_STATE))
        st, nh, _ = integrate_one(y0[j], pj, fast, act, roads[road_of[j]], wheelbase, start[j],
                                  xb, cv, cs, t_end[j], dt[j], tol[j], rec_every[j], hist_t[j],
                                  hist_s[j], hist_v[j], hist_y[j], st_, st_, sy_,
                                  final[j])  # fmt: skip
        status[j] = st
        n_hist[j] = nh


# ``integrate_one``'s helpers at constant speed: its speed profile ``xb = (0, t_end)`` has one
# interval, so ``ppval`` needs no search of the breaks (the same Horner sums, the same numbers)
@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _ppval0(xb, c, t):
    dt = t - xb[0]
    acc = 0.0
    for m in range(c.shape[0]):
        acc = acc * dt + c[m, 0]
    return acc


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _time_at0(xb, cv, cs, s_target, ta, tb):
    """``_time_at`` on ``_ppval0``."""
    t = ta
    lo, hi = ta, tb
    for _ in range(60):
        f = _ppval0(xb, cs, t) - s_target
        if f < 0.0:
            lo = t
        else:
            hi = t
        step = f / _ppval0(xb, cv, t)
        tn = t - step
        if not (lo < tn < hi):
            tn = 0.5 * (lo + hi)
        if abs(tn - t) <= 1e-15 * (1.0 + abs(t)):
            return tn
        t = tn
    return t


@nb.njit(fastmath=CONTRACT, cache=True)
def _substep0(p, fast, act, y, s, t, h, xb, cv, wheelbase, zf0, slope_f, sf0, zr0, slope_r, sr0):
    """``_substep`` on ``_ppval0``."""
    hh = 0.5 * h
    v1 = _ppval0(xb, cv, t)
    vm = _ppval0(xb, cv, t + hh)
    v4 = _ppval0(xb, cv, t + h)
    s2 = s + hh * v1
    s3 = s + hh * vm
    s4 = s + h * vm
    r = rk4_step(p, 0, fast, act, y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], h,
                 zf0 + slope_f * (s - sf0), zf0 + slope_f * (s2 - sf0),
                 zf0 + slope_f * (s3 - sf0), zf0 + slope_f * (s4 - sf0),
                 slope_f * v1, slope_f * vm, slope_f * vm, slope_f * v4,
                 zr0 + slope_r * (s - wheelbase - sr0), zr0 + slope_r * (s2 - wheelbase - sr0),
                 zr0 + slope_r * (s3 - wheelbase - sr0), zr0 + slope_r * (s4 - wheelbase - sr0),
                 slope_r * v1, slope_r * vm, slope_r * vm, slope_r * v4)  # fmt: skip
    return r, s + h / 6.0 * (v1 + 4.0 * vm + v4)


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _stop_sides(p, y0, y2, y4, y6):
    """``_stop_side`` of the four switches at once (the pitch's sine taken once)."""
    sth, _ = small_sin_cos(y2)
    d_f = y0 - p[L.L_F, 0] * sth - y4
    d_r = y0 + p[L.L_R, 0] * sth - y6
    return (-d_f > p[L.STOP_JOUNCE, 0], d_f > p[L.STOP_REBOUND, 0],
            -d_r > p[L.STOP_JOUNCE, 0], d_r > p[L.STOP_REBOUND, 0])  # fmt: skip


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _stop_crossed1(p, y, r):
    """``_stop_crossed``: True when a step from ``y`` to ``r`` engages or releases a stop."""
    a = _stop_sides(p, y[0], y[2], y[4], y[6])
    b = _stop_sides(p, r[0], r[2], r[4], r[6])
    return a[0] != b[0] or a[1] != b[1] or a[2] != b[2] or a[3] != b[3]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _after(xs, n, x, j):
    """The first index ``j`` with ``xs[j] > x`` (``np.searchsorted(xs[:n], x, "right")``),
    walked from the previous answer ``j``: the axles only move forward, so a step moves it by
    a knot or two, where the search took ``log2 n`` probes of the whole table."""
    while j < n and xs[j] <= x:
        j += 1
    while j > 0 and xs[j - 1] > x:
        j -= 1
    return j


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _piece_at(xs, zs, n, s, j):
    """``road_piece`` of a profile (``_profile_piece``) for ``j = searchsorted(xs, s, "right")``."""
    i = j - 1
    if i < 0:
        return zs[0], 0.0, s
    if i >= n - 1:
        return zs[n - 1], 0.0, s
    return zs[i], (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), xs[i]


@nb.njit(fastmath=CONTRACT, cache=True)
def search_one(y0, p, fast, act, road, wheelbase, start, xb, cv, cs, t_end, dt, tol, rec_every,
               hist_t, hist_s, hist_v, hist_y, final, check, lim, seat, ext):  # fmt: skip
    """``integrate_one`` at constant speed without sections, for a profile road
    (``RoadProfile.pack()``): every step's numbers are ``integrate_one``'s (its helpers without
    the search of the speed profile's one interval, the road's knots found by running indices).

    With ``check``, every recorded sample's constraint signals (``_sample``) go to ``seat`` (the
    seat's acceleration, m/s^2) and the running extremes ``ext`` (7,), and the pass stops at the
    first sample past which a constraint is broken by more than ``BAND`` (a maximum or minimum
    over the samples cannot come back within its limit). ``lim``: the limit on ``|x_b''|``
    (m/s^2), the smallest load ratio, 1.0 to check the stops' travel, the static tyre loads
    (2, N), 1.0 for the preloaded law (tyre forces are the loads), the seat's offset (m).

    Returns ``(status, n_history, stopped)``."""
    n = int(road[1])
    xs = road[2:2 + n]
    zs = road[2 + n:2 + 2 * n]
    y = np.empty(L.N_STATE)
    for q in range(L.N_STATE):
        y[q] = y0[q]
    s = start
    t = 0.0
    n_steps = int(math.ceil(t_end / dt - 1e-9))
    n_hist = 0
    status = STATUS_OK
    stopped = False
    jf = _after(xs, n, s + tol, 0)
    jr = _after(xs, n, (s - wheelbase) + tol, 0)
    kf = 0
    kr = 0
    uf = 0
    ur = 0
    if rec_every > 0 and n_hist < hist_t.shape[0]:
        hist_t[0] = 0.0
        hist_s[0] = s
        hist_v[0] = _ppval0(xb, cv, 0.0)
        for q in range(L.N_STATE):
            hist_y[0, q] = y[q]
        n_hist = 1
        if check:
            seat[0], uf, ur = _sample(p, fast, act, y, s, hist_v[0], xs, zs, n, wheelbase, lim,
                                      ext, uf, ur)  # fmt: skip
    for i in range(n_steps):
        t_target = min((i + 1) * dt, t_end)
        while t < t_target:
            s_target = start + _ppval0(xb, cs, t_target)
            jf = _after(xs, n, s + tol, jf)
            cf = xs[jf] if jf < n else math.inf
            jr = _after(xs, n, (s - wheelbase) + tol, jr)
            cr = xs[jr] if jr < n else math.inf
            cr += wheelbase
            c = min(cf, cr)
            hit = False
            if c < s_target - tol:
                t_new = _time_at0(xb, cv, cs, c - start, t, t_target)
                hit = True
            elif c <= s_target + tol:
                t_new = t_target
                hit = True
            else:
                t_new = t_target
            h = t_new - t
            s_mid = 0.5 * (s + (c if hit else s_target))
            kf = _after(xs, n, s_mid, kf)
            zf0, slope_f, sf0 = _piece_at(xs, zs, n, s_mid, kf)
            kr = _after(xs, n, s_mid - wheelbase, kr)
            zr0, slope_r, sr0 = _piece_at(xs, zs, n, s_mid - wheelbase, kr)
            r, s_new = _substep0(p, fast, act, y, s, t, h, xb, cv, wheelbase,
                                zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
            if act and _stop_crossed1(p, y, r):
                lo, hi = 0.0, 1.0
                for _ in range(48):
                    mid = 0.5 * (lo + hi)
                    rm, _ = _substep0(p, fast, act, y, s, t, mid * h, xb, cv, wheelbase,
                                     zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
                    if _stop_crossed1(p, y, rm):
                        hi = mid
                    else:
                        lo = mid
                if hi < 1.0:
                    h = hi * h
                    r, s_new = _substep0(p, fast, act, y, s, t, h, xb, cv, wheelbase,
                                        zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
                    t_new = t + h
                    hit = False
            for q in range(L.N_STATE):
                y[q] = r[q]
            s = s_new
            t = t_new
            if hit:
                s = c
        if out_of_range(p, 0, y[0], y[2], y[4], y[6]):
            status = STATUS_DIVERGED
            break
        if rec_every > 0 and (i + 1) % rec_every == 0 and n_hist < hist_t.shape[0]:
            vt = _ppval0(xb, cv, t)
            hist_t[n_hist] = t
            hist_s[n_hist] = s
            hist_v[n_hist] = vt
            for q in range(L.N_STATE):
                hist_y[n_hist, q] = y[q]
            n_hist += 1
            if check:
                seat[n_hist - 1], uf, ur = _sample(p, fast, act, y, s, vt, xs, zs, n, wheelbase,
                                                   lim, ext, uf, ur)  # fmt: skip
                if _broken(p, ext, lim):
                    stopped = True
                    break
    for q in range(L.N_STATE):
        final[q] = y[q] if status == STATUS_OK else np.nan
    return status, n_hist, stopped


# the band within which the kernel's own figures leave a constraint to ``ride``'s measures
# (theirs differ in the last bits: road heights on the roads laid end to end, libm's sine)
BAND = 1e-6


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _sample(p, fast, act, y, s, v, xs, zs, n, wheelbase, lim, ext, jf, jr):
    """The constraints' signals at one recorded sample (``pass_signals``'s to rounding: the
    sine and cosine are the model's series),
    folded into the pass's running extremes ``ext``; returns the seat's acceleration.

    ``ext``: the largest ``|x_b''|`` (m/s^2); per axle the smallest load margin (the load
    ratio less its limit; with unilateral tyres also the tyre's compression times its
    stiffness over the static load: the ratio is 0 where the tyre leaves the road, so a
    margin at or below 0 is a broken limit either way); per axle the largest compression
    and extension of the suspension (m). ``jf, jr``: the running indices of the axles' knots
    (``_after``), returned moved on with the seat's acceleration."""
    jf = _after(xs, n, s, jf)
    z0, slope, s0 = _piece_at(xs, zs, n, s, jf)
    zf = z0 + slope * (s - s0)
    zfd = slope * v
    jr = _after(xs, n, s - wheelbase, jr)
    z0, slope, s0 = _piece_at(xs, zs, n, s - wheelbase, jr)
    zr = z0 + slope * (s - wheelbase - s0)
    zrd = slope * v
    f_f, f_r, pt_f, pt_r, sth, cth = forces(p, 0, fast, act, y[0], y[1], y[2], y[3], y[4], y[5],
                                            y[6], y[7], zf, zfd, zr, zrd)  # fmt: skip
    a = _newton_euler(p, 0, f_f, f_r, pt_f, pt_r, cth, p[L.G, 0])
    ext[0] = max(ext[0], abs(a[0]))
    pre = lim[5] != 0.0
    m_f = (pt_f if pre else pt_f + lim[3]) / lim[3] - lim[1]
    m_r = (pt_r if pre else pt_r + lim[4]) / lim[4] - lim[1]
    if pre and p[L.UNILATERAL, 0] > 0.0:
        m_f = min(m_f, p[L.K_F1, 0] * (p[L.T_F, 0] - (y[4] - zf)) / lim[3])
        m_r = min(m_r, p[L.K_R1, 0] * (p[L.T_R, 0] - (y[6] - zr)) / lim[4])
    ext[1] = min(ext[1], m_f)
    ext[2] = min(ext[2], m_r)
    d_f = y[0] - p[L.L_F, 0] * sth - y[4]
    d_r = y[0] + p[L.L_R, 0] * sth - y[6]
    ext[3] = max(ext[3], -d_f)
    ext[4] = max(ext[4], -d_r)
    ext[5] = max(ext[5], d_f)
    ext[6] = max(ext[6], d_r)
    return a[0] - lim[6] * (cth * a[1] - sth * y[3] * y[3]), jf, jr


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _broken(p, ext, lim):
    """True when the extremes ``ext`` break a constraint by more than ``BAND``."""
    if ext[0] > lim[0] * (1.0 + BAND) or ext[1] < -BAND or ext[2] < -BAND:
        return True
    if lim[2] != 0.0:
        top = 1.0 + BAND
        jou = p[L.STOP_JOUNCE, 0]
        reb = p[L.STOP_REBOUND, 0]
        if (ext[3] / jou > top or ext[4] / jou > top or ext[5] / reb > top
                or ext[6] / reb > top):  # fmt: skip
            return True
    return False


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def search_kernel(y0, p, fast, act, roads, road_of, wheelbase, start, v, t_end, dt, tol,
                  rec_every, hist_t, hist_s, hist_v, hist_y, n_hist, final, status, check, lim,
                  stopped, seat, ext):  # fmt: skip
    """``roads_kernel`` on ``search_one`` (profile roads only): the same passes, the same
    numbers; with ``check`` each pass's constraint signals into ``seat[j]`` and ``ext[j]`` and the
    pass stopped at its first sample that plainly breaks a constraint (``stopped[j]`` 1 then).
    The passes come sorted by length, so they are taken paired (``_paired``: 0, M-1, 1, M-2,
    ...): each thread's share holds short and long alike."""
    m_total = v.shape[0]
    for i in nb.prange(m_total):
        j = _paired(i, m_total)
        pj = np.empty((L.N_PARAM, 1))
        for q in range(L.N_PARAM):
            pj[q, 0] = p[j, q]
        xb = np.empty(2)
        xb[0] = 0.0
        xb[1] = t_end[j]
        cv = np.empty((1, 1))
        cv[0, 0] = v[j]
        cs = np.empty((2, 1))
        cs[0, 0] = v[j]
        cs[1, 0] = 0.0
        st, nh, cut = search_one(y0[j], pj, fast, act, roads[road_of[j]], wheelbase, start[j],
                                 xb, cv, cs, t_end[j], dt[j], tol[j], rec_every[j], hist_t[j],
                                 hist_s[j], hist_v[j], hist_y[j], final[j], check,
                                 lim, seat[j], ext[j])  # fmt: skip
        status[j] = st
        n_hist[j] = nh
        stopped[j] = 1 if cut else 0
