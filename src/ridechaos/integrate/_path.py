"""Scalar RK4 path for any speed profile: time histories and variable-speed sections.

The position ``s`` of the front axle is integrated with the state (``s' = v(t)``). The road's
corners do not fall on steps at variable speed, so a step that would cross a corner of the
front or rear road is split at the instant the axle reaches it. That instant comes from the
profile's exact antiderivative (a root-find to machine precision), and ``s`` is set to the
corner there, so every sub-step lies on one road piece and RK4 keeps its order. A front-axle
corner at a hump's start is also a Poincaré-section event, so sections need no interpolation.
"""

import math

import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.model import _layout as L
from ridechaos.model._equations import out_of_range, rk4_step, small_sin_cos
from ridechaos.road._pieces import next_corner, road_piece

STATUS_OK = 0
STATUS_DIVERGED = 1


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _interval(xb, t):
    n = xb.shape[0] - 1
    i = np.searchsorted(xb, t, side="right") - 1
    return min(max(i, 0), n - 1)


@nb.njit(fastmath=CONTRACT, cache=True)
def ppval(xb, c, t):
    """Evaluate a scipy-convention piecewise polynomial at ``t`` (extrapolating at the ends)."""
    i = _interval(xb, t)
    dt = t - xb[i]
    acc = 0.0
    for m in range(c.shape[0]):
        acc = acc * dt + c[m, i]
    return acc


@nb.njit(fastmath=CONTRACT, cache=True)
def _time_at(xb, cv, cs, s_target, ta, tb):
    """The time in ``[ta, tb]`` at which the travelled distance reaches ``s_target``."""
    t = ta
    lo, hi = ta, tb
    for _ in range(60):
        f = ppval(xb, cs, t) - s_target
        if f < 0.0:
            lo = t
        else:
            hi = t
        step = f / ppval(xb, cv, t)
        tn = t - step
        if not (lo < tn < hi):
            tn = 0.5 * (lo + hi)
        if abs(tn - t) <= 1e-15 * (1.0 + abs(t)):
            return tn
        t = tn
    return t


@nb.njit(fastmath=CONTRACT, cache=True)
def _substep(p, fast, act, y, s, t, h, xb, cv, wheelbase, zf0, slope_f, sf0, zr0, slope_r, sr0):
    """One RK4 step of length ``h`` from ``(y, s, t)`` on the road pieces given (the front's
    ``z = zf0 + slope_f (x - sf0)``, the rear's likewise); returns the new state and ``s``."""
    hh = 0.5 * h
    v1 = ppval(xb, cv, t)
    vm = ppval(xb, cv, t + hh)
    v4 = ppval(xb, cv, t + h)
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
def _stop_side(p, y0, y2, y4, y6, k):
    """Which side of stop switch ``k`` (0/1 front jounce/rebound, 2/3 rear) the state is on."""
    sth, _ = small_sin_cos(y2)
    if k < 2:
        d = y0 - p[L.L_F, 0] * sth - y4
    else:
        d = y0 + p[L.L_R, 0] * sth - y6
    if k % 2 == 0:
        return -d > p[L.STOP_JOUNCE, 0]
    return d > p[L.STOP_REBOUND, 0]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _stop_crossed(p, y, r):
    """True when a step from ``y`` to ``r`` engages or releases a stop."""
    for k in range(4):
        if _stop_side(p, y[0], y[2], y[4], y[6], k) != _stop_side(p, r[0], r[2], r[4], r[6], k):
            return True
    return False


@nb.njit(fastmath=CONTRACT, cache=True)
def integrate_one(y0, p, fast, act, road, wheelbase, start, xb, cv, cs, t_end, dt,
                  tol, rec_every, hist_t, hist_s, hist_v, hist_y, sec_t, sec_v, sec_y,
                  final):  # fmt: skip
    """Integrate one trajectory from ``t = 0`` to ``t_end`` with steps ``dt`` (s).

    ``p`` is (N_PARAM, 1); ``xb, cv, cs`` the profile's breaks and the coefficients of ``v``
    and of the distance travelled. Every ``rec_every`` steps (0: never) the state goes to the
    history arrays ``hist_*``; every time the front axle reaches a hump start the state goes
    to ``sec_*``. Returns ``(status, n_history, n_section)``; ``final`` receives the last state.
    """
    y = np.empty(L.N_STATE)
    for q in range(L.N_STATE):
        y[q] = y0[q]
    s = start
    t = 0.0
    n_steps = int(math.ceil(t_end / dt - 1e-9))
    n_hist = 0
    n_sec = 0
    status = STATUS_OK
    if rec_every > 0 and n_hist < hist_t.shape[0]:
        hist_t[0] = 0.0
        hist_s[0] = s
        hist_v[0] = ppval(xb, cv, 0.0)
        for q in range(L.N_STATE):
            hist_y[0, q] = y[q]
        n_hist = 1
    for i in range(n_steps):
        t_target = min((i + 1) * dt, t_end)
        while t < t_target:
            s_target = start + ppval(xb, cs, t_target)
            cf, kind = next_corner(s, road, tol)
            cr, _ = next_corner(s - wheelbase, road, tol)
            cr += wheelbase
            c = min(cf, cr)
            hit = False
            if c < s_target - tol:
                t_new = _time_at(xb, cv, cs, c - start, t, t_target)
                hit = True
            elif c <= s_target + tol:
                t_new = t_target
                hit = True
            else:
                t_new = t_target
            h = t_new - t
            s_mid = 0.5 * (s + (c if hit else s_target))
            zf0, slope_f, sf0 = road_piece(s_mid, road)
            zr0, slope_r, sr0 = road_piece(s_mid - wheelbase, road)
            r, s_new = _substep(p, fast, act, y, s, t, h, xb, cv, wheelbase,
                                zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
            if act and _stop_crossed(p, y, r):
                # a bump or rebound stop engages or lets go inside the step: the force's slope
                # jumps there, so the step ends just past that instant (bisection on the step
                # fraction) and RK4 keeps its order, as at the road's corners
                lo, hi = 0.0, 1.0
                for _ in range(48):
                    mid = 0.5 * (lo + hi)
                    rm, _ = _substep(p, fast, act, y, s, t, mid * h, xb, cv, wheelbase,
                                     zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
                    if _stop_crossed(p, y, rm):
                        hi = mid
                    else:
                        lo = mid
                if hi < 1.0:
                    h = hi * h
                    r, s_new = _substep(p, fast, act, y, s, t, h, xb, cv, wheelbase,
                                        zf0, slope_f, sf0, zr0, slope_r, sr0)  # fmt: skip
                    t_new = t + h
                    hit = False
            for q in range(L.N_STATE):
                y[q] = r[q]
            s = s_new
            t = t_new
            if hit:
                s = c
                if c == cf and kind == 0 and n_sec < sec_t.shape[0]:
                    sec_t[n_sec] = t
                    sec_v[n_sec] = ppval(xb, cv, t)
                    for q in range(L.N_STATE):
                        sec_y[n_sec, q] = y[q]
                    n_sec += 1
        if out_of_range(p, 0, y[0], y[2], y[4], y[6]):
            status = STATUS_DIVERGED
            break
        if rec_every > 0 and (i + 1) % rec_every == 0 and n_hist < hist_t.shape[0]:
            hist_t[n_hist] = t
            hist_s[n_hist] = s
            hist_v[n_hist] = ppval(xb, cv, t)
            for q in range(L.N_STATE):
                hist_y[n_hist, q] = y[q]
            n_hist += 1
    for q in range(L.N_STATE):
        final[q] = y[q] if status == STATUS_OK else np.nan
    return status, n_hist, n_sec


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def pass_kernel(y0, p, fast, act, road, wheelbase, start, xb, cv, cs, t_end, dt, tol,
                sec_t, sec_v, sec_y, n_sec, final, status, no_history):  # fmt: skip
    """Run ``M`` variable-speed passes in parallel (one per parameter set / initial state).

    ``no_history`` is 0; it reaches ``integrate_one`` as its ``decimate`` (keep no history)
    through an argument, so that ``integrate_one`` is compiled once for an ``int64`` there, the
    signature ``simulate_history`` uses, not a second time for the literal 0."""
    m_total = y0.shape[0]
    for j in nb.prange(m_total):
        pj = np.empty((L.N_PARAM, 1))
        for q in range(L.N_PARAM):
            pj[q, 0] = p[j, q]
        ht = np.empty(0)
        hy = np.empty((0, L.N_STATE))
        st, _, ns = integrate_one(y0[j], pj, fast, act, road, wheelbase, start, xb, cv, cs,
                                  t_end, dt, tol, no_history, ht, ht, ht, hy, sec_t[j], sec_v[j],
                                  sec_y[j], final[j])  # fmt: skip
        status[j] = st
        n_sec[j] = ns


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def road_kernel(y0, p, fast, act, road, wheelbase, start, v, t_end, dt, tol, rec_every,
                hist_t, hist_s, hist_v, hist_y, n_hist, final, status):  # fmt: skip
    """``M`` constant-speed runs over one road (any road: a profile or a hump field), one per
    speed ``v[j]`` (m/s), in parallel, each with its time history: ``integrate_one`` with the
    profile ``v(t) = v[j]`` for ``t_end[j]`` s in steps ``dt[j]``, a sample every
    ``rec_every[j]`` steps into row ``j`` of ``hist_*``."""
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
        st, nh, _ = integrate_one(y0[j], pj, fast, act, road, wheelbase, start, xb, cv, cs,
                                  t_end[j], dt[j], tol, rec_every[j], hist_t[j], hist_s[j],
                                  hist_v[j], hist_y[j], st_, st_, sy_, final[j])  # fmt: skip
        status[j] = st
        n_hist[j] = nh
