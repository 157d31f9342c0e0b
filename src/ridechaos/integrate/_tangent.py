"""The half car's stroboscopic map with its exact derivative, batched over trajectories.

For periodic orbits (:mod:`ridechaos.orbits`): each trajectory runs ``n`` excitation periods at
constant speed over the same road table as the constant-speed kernel, and carries its 8 x 8
tangent matrix through the same RK4 stages (the variational equations of the discrete map), from
the analytic Jacobian of the accelerations. Steps are cut where a switching function changes
sign (damper direction, tyre contact, stop engagement), so every sub-step integrates a smooth
field, and the tangent takes each located crossing's motion with the state (the saltation
matrix, in the limit of small steps). It also integrates
``tr J`` (for the Liouville check) and counts the events of a period: damper direction switches,
tyre lift-offs and stop engagements."""

import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.integrate._jacobian import jacobian_rows
from ridechaos.integrate._switches import (
    N_SWITCH,
    _crossing,
    _rhs,
    _substep_ends,
    _switch_gradient,
    road_at,
    stops_engaged,
    switch_values,
)
from ridechaos.model._equations import out_of_range


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _stage(p, i, fast, act, y, zf, zfd, zr, zrd, tm, jr, k_out, dk_out):
    """One RK4 stage: ``k = f(y)`` and ``dk = (df/dy) tm``; returns ``(on_f, on_r, dd_f, dd_r,
    tr J)``."""
    on_f, on_r, dd_f, dd_r, a = jacobian_rows(p, i, fast, act, y, zf, zfd, zr, zrd, jr)
    k_out[0], k_out[1], k_out[2], k_out[3] = y[1], a[0], y[3], a[1]
    k_out[4], k_out[5], k_out[6], k_out[7] = y[5], a[2], y[7], a[3]
    for c in range(8):
        for r in range(4):
            dk_out[2 * r, c] = tm[2 * r + 1, c]
            s = 0.0
            for q in range(8):
                s += jr[r, q] * tm[q, c]
            dk_out[2 * r + 1, c] = s
    return on_f, on_r, dd_f, dd_r, jr[0, 1] + jr[1, 3] + jr[2, 5] + jr[3, 7]


@nb.njit(fastmath=CONTRACT, cache=True)
def _stage_side(p, i, fast, act, y, zf, zfd, zr, zrd, tm, jr, k_out, dk_out, eps, yn):
    """A stage on a switching surface, seen from one side: evaluated ``eps`` (s; > 0 after
    the switch, < 0 before it) along the flow, so the field and its Jacobian are the ones of
    the side the sub-step integrates (rounding may have put the located state on either)."""
    _stage(p, i, fast, act, y, zf, zfd, zr, zrd, tm, jr, k_out, dk_out)
    for q in range(8):
        yn[q] = y[q] + eps * k_out[q]
    return _stage(p, i, fast, act, yn, zf + eps * zfd, zfd, zr + eps * zrd, zrd, tm, jr, k_out,
                  dk_out)  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True)
def _substep(p, i, fast, act, y, tm, a, b, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
             side_start, side_end, yo, to, w, d1, d2, d3, d4):  # fmt: skip
    """The RK4 sub-step from fraction ``a`` to ``b`` of a step of length ``h`` (road piece from
    ``zf1, zr1`` with slopes ``slope_f, slope_r`` over the step's length ``dsk``), with its
    derivative: ``yo``, ``to`` (aliasing neither ``y`` nor ``tm``) get the new state and
    tangent. ``side_start`` / ``side_end``: the sub-step starts / ends on a switch (one-sided
    stages). ``w`` (9, 8)
    rows: jr (4), k1..k4 and a scratch vector. Returns ``(int tr J, on_f, on_r, dd_f,
    dd_r)`` of the first stage. With ``a = 0, b = 1`` and no sides this is exactly the step of
    the constant-speed kernel."""
    jr = w[0:4]
    k1, k2, k3, k4, ys, yn = w[4], w[5], w[6], w[7], yo, w[8]
    hs = (b - a) * h
    hh = 0.5 * hs
    zfa, zra, zfm, zrm, zfb, zrb = road_at(a, b, dsk, zf1, slope_f, zr1, slope_r)
    eps = 1e-9 * hs
    if side_start:
        on_f, on_r, ddf, ddr, t1 = _stage_side(p, i, fast, act, y, zfa, zfd, zra, zrd, tm, jr,
                                               k1, d1, eps, yn)  # fmt: skip
    else:
        on_f, on_r, ddf, ddr, t1 = _stage(p, i, fast, act, y, zfa, zfd, zra, zrd, tm, jr, k1, d1)
    for q in range(8):
        ys[q] = y[q] + hh * k1[q]
        for c in range(8):
            to[q, c] = tm[q, c] + hh * d1[q, c]
    t2 = _stage(p, i, fast, act, ys, zfm, zfd, zrm, zrd, to, jr, k2, d2)[4]
    for q in range(8):
        ys[q] = y[q] + hh * k2[q]
        for c in range(8):
            to[q, c] = tm[q, c] + hh * d2[q, c]
    t3 = _stage(p, i, fast, act, ys, zfm, zfd, zrm, zrd, to, jr, k3, d3)[4]
    for q in range(8):
        ys[q] = y[q] + hs * k3[q]
        for c in range(8):
            to[q, c] = tm[q, c] + hs * d3[q, c]
    if side_end:
        t4 = _stage_side(p, i, fast, act, ys, zfb, zfd, zrb, zrd, to, jr, k4, d4, -eps, yn)[4]
    else:
        t4 = _stage(p, i, fast, act, ys, zfb, zfd, zrb, zrd, to, jr, k4, d4)[4]
    h6 = hs / 6.0
    for q in range(8):
        yo[q] = y[q] + h6 * (k1[q] + 2.0 * (k2[q] + k3[q]) + k4[q])
        for c in range(8):
            to[q, c] = tm[q, c] + h6 * (d1[q, c] + 2.0 * (d2[q, c] + d3[q, c]) + d4[q, c])
    return h6 * (t1 + 2.0 * (t2 + t3) + t4), on_f, on_r, ddf, ddr


MAX_SPLITS = 8


@nb.njit(fastmath=CONTRACT, cache=True)
def _orbit_lane(i, y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, n_base, n_per,
                split, out_y, out_m, out_tr, out_ev, out_salt, status):  # fmt: skip
    """Trajectory ``i`` of ``orbit_kernel``. A function of its own, called in the kernel's
    parallel loop: Numba's parallel passes then see a loop of one call instead of this body,
    which they took most of the kernel's compile on."""
    n_sub = frac.shape[0]
    y = np.empty(8)
    for q in range(8):
        y[q] = y0[i, q]
    tm = np.eye(8)
    yt = np.empty(8)
    tt = np.empty((8, 8))
    ywork = np.empty(8)
    w = np.empty((9, 8))
    ks = np.empty((5, 8))
    d1, d2, d3, d4 = (np.empty((8, 8)), np.empty((8, 8)), np.empty((8, 8)),
                      np.empty((8, 8)))  # fmt: skip
    g0 = np.empty(N_SWITCH)
    g1 = np.empty(N_SWITCH)
    gw = np.empty(N_SWITCH)
    da, db, gv, r_prev = np.empty(8), np.empty(8), np.empty(8), np.zeros(8)
    ys2, yn2 = np.empty(8), np.empty(8)
    jr2, ks2, dd2 = np.empty((4, 8)), np.empty((4, 8)), np.empty((2, 4, 8))
    tr = 0.0
    n_salt = 0
    ev = np.zeros(6, dtype=np.int64)
    prev_on_f, prev_on_r, prev_sf, prev_sr = True, True, 0.0, 0.0
    prev_st_f, prev_st_r = False, False
    first = True
    dt = ds / v[i]
    ok = True
    for n in range(n_base, n_base + n_per):
        for k in range(n_sub):
            fa = 1.0 if n + foff[k] >= 0 else 0.0
            ra = 1.0 if n + roff[k] >= 0 else 0.0
            dsk = frac[k] * ds
            slope_f = fa * sf[k]
            slope_r = ra * sr[k]
            zf1 = fa * zf[k]
            zr1 = ra * zr[k]
            zfd = slope_f * v[i]
            zrd = slope_r * v[i]
            h = frac[k] * dt
            a = 0.0
            nsw = 0
            if split:
                switch_values(p, i, fast, act, y, zf1, zfd, zr1, zrd, g0)
            while True:
                d_tr, on_f, on_r, ddf, ddr = _substep(
                    p, i, fast, act, y, tm, a, 1.0, h, dsk, zf1, slope_f, zr1, slope_r, zfd,
                    zrd, nsw > 0, nsw < 0, yt, tt, w, d1, d2, d3, d4)  # fmt: skip
                # (side_end as runtime bools, False here and True below: a literal would
                # make a second signature of _substep to compile)
                kk = -1
                c = 1.0
                if split and nsw < MAX_SPLITS:
                    switch_values(p, i, fast, act, yt, zf1 + slope_f * dsk, zfd,
                                  zr1 + slope_r * dsk, zrd, g1)  # fmt: skip
                    for s in range(N_SWITCH):
                        if (g0[s] > 0.0) != (g1[s] > 0.0):
                            cs = _crossing(p, i, fast, act, y, a, 1.0, h, dsk, zf1, slope_f,
                                           zr1, slope_r, zfd, zrd, nsw > 0, s, g0[s], g1[s],
                                           gw, ywork, ks)  # fmt: skip
                            if cs < c:
                                c, kk = cs, s
                if kk >= 0:  # cut the step at the first crossing
                    d_tr, on_f, on_r, ddf, ddr = _substep(
                        p, i, fast, act, y, tm, a, c, h, dsk, zf1, slope_f, zr1, slope_r,
                        zfd, zrd, nsw > 0, kk >= 0, yt, tt, w, d1, d2, d3, d4)  # fmt: skip
                st_f, st_r = stops_engaged(p, i, act, yt)
                if not first:
                    ev[0] += prev_on_f and not on_f
                    ev[1] += prev_on_r and not on_r
                    ev[2] += (ddf > 0.0) != (prev_sf > 0.0)
                    ev[3] += (ddr > 0.0) != (prev_sr > 0.0)
                    ev[4] += st_f and not prev_st_f
                    ev[5] += st_r and not prev_st_r
                first = False
                prev_on_f, prev_on_r, prev_sf, prev_sr = on_f, on_r, ddf, ddr
                prev_st_f, prev_st_r = st_f, st_r
                tr += d_tr
                if nsw > 0 or kk >= 0:
                    # the sub-step's ends are located crossings, which move with the
                    # state: the tangent takes their derivative through the discrete
                    # sub-steps (in the limit of small steps, the saltation matrix
                    # I + (f+ - f-) grad(g)^T / (dg/dt); I where the field is continuous)
                    _substep_ends(p, i, fast, act, y, a, c, h, dsk, zf1, slope_f, zr1,
                                  slope_r, zfd, zrd, nsw > 0, kk >= 0, da, db, jr2, ks2, dd2,
                                  ys2, yn2)  # fmt: skip
                    if nsw > 0:  # it started at the previous crossing
                        for q in range(8):
                            for cc in range(8):
                                tt[q, cc] += da[q] * r_prev[cc]
                    if kk >= 0:  # it ends at this one: g(y(c), c) = 0 fixes dc / dy0
                        g_c = _switch_gradient(p, i, fast, kk, yt, zf1 + slope_f * (c * dsk),
                                               zfd, zr1 + slope_r * (c * dsk), zrd,
                                               slope_f * dsk, slope_r * dsk, gv)  # fmt: skip
                        den = g_c
                        for q in range(8):
                            den += gv[q] * db[q]
                        for cc in range(8):
                            acc_c = 0.0
                            for q in range(8):
                                acc_c += gv[q] * tt[q, cc]
                            r_prev[cc] = -acc_c / den
                        for q in range(8):
                            for cc in range(8):
                                tt[q, cc] += db[q] * r_prev[cc]
                for q in range(8):
                    y[q] = yt[q]
                    for cc in range(8):
                        tm[q, cc] = tt[q, cc]
                if kk < 0:
                    break
                # a tyre's compression changing sign while its unclipped force is
                # positive: the force jumps by that force (counted; the tangent took it)
                if kk == 2 or kk == 4:
                    switch_values(p, i, fast, act, y, zf1 + slope_f * (c * dsk), zfd,
                                  zr1 + slope_r * (c * dsk), zrd, gw)  # fmt: skip
                    raw = gw[kk + 1]
                    before = (g0[kk] > 0.0) and (g0[kk + 1] > 0.0)
                    after = (not g0[kk] > 0.0) and (raw > 0.0)
                    jump = ((1.0 if after else 0.0) - (1.0 if before else 0.0)) * max(raw, 0.0)
                    if jump != 0.0:
                        n_salt += 1
                # the rest of the step starts on the switch: its side's switching values
                _rhs(p, i, fast, act, y, zf1 + slope_f * (c * dsk), zfd,
                     zr1 + slope_r * (c * dsk), zrd, ywork)  # fmt: skip
                eps = 1e-9 * (1.0 - c) * h
                for q in range(8):
                    ywork[q] = y[q] + eps * ywork[q]
                switch_values(p, i, fast, act, ywork, zf1 + slope_f * (c * dsk) + eps * zfd,
                              zfd, zr1 + slope_r * (c * dsk) + eps * zrd, zrd, g0)  # fmt: skip
                a = c
                nsw += 1
                if 1.0 - a <= 1e-14:
                    break
            if out_of_range(p, i, y[0], y[2], y[4], y[6]):
                ok = False
                break
        if not ok:
            break
    status[i] = 0 if ok else 1
    for q in range(8):
        out_y[i, q] = y[q] if ok else np.nan
        for c in range(8):
            out_m[i, q, c] = tm[q, c] if ok else np.nan
    out_tr[i] = tr
    out_salt[i] = n_salt
    for q in range(6):
        out_ev[i, q] = ev[q]


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def orbit_kernel(y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, n_base, n_per,
                 split, out_y, out_m, out_tr, out_ev, out_salt, status):  # fmt: skip
    """``n_per`` excitation periods of the RK4 map from ``y0`` at constant speeds ``v``
    (``p`` is ``(N_PARAM, M)``: parameter slot first, as in a kernel block), with
    its derivative: ``out_y`` (M, 8) the end state, ``out_m`` (M, 8, 8) ``d y_end / d y0``,
    ``out_tr`` (M,) the RK4 quadrature of ``int tr J dt`` (the flow's saltation factors are
    1 for the half car's switches), ``out_ev`` (M, 6) the events over the run (lift-offs front, rear; damper
    direction switches front, rear; stop engagements front, rear), ``out_salt`` (M,) the
    number of touchdowns with a force jump, ``status`` (M,) 0 ok, 1 left the physical range. The road
    is the endless field in its periodic regime: period index ``n_base`` on, where both axles
    are on the humps.

    With ``split`` each step is cut at the located instants a switching function
    (:func:`switch_values`) changes sign, so every sub-step integrates a smooth field and the
    map and its derivative keep RK4's order. A crossing's fraction moves with the state; the
    tangent takes that through the discrete sub-steps (:func:`_substep_ends`), so it is the
    derivative of the map that is integrated; where the field jumps (a damped unilateral tyre
    touching down: its force jumps from 0 to ``-c e'``) this is what tends to the saltation
    matrix. Without ``split`` this is the map of the constant-speed kernel, step for
    step."""
    for lane in nb.prange(v.shape[0]):
        # one integer type for the lane (the parallel loop's index is unsigned): the called
        # functions then compile for one signature, not two
        _orbit_lane(np.int64(lane), y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds,
                    n_base, n_per, split, out_y, out_m, out_tr, out_ev, out_salt,
                    status)  # fmt: skip
