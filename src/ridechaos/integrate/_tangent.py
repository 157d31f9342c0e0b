"""The half car's stroboscopic map with its exact derivative, batched over trajectories.

For periodic orbits (:mod:`ridechaos.orbits`): each trajectory runs ``n`` excitation periods at
constant speed over the same road table as the constant-speed kernel, and carries its 8 x 8
tangent matrix through the same RK4 stages (the variational equations of the discrete map), from
the analytic Jacobian of the accelerations. Steps are cut where a switching function changes
sign (damper direction, tyre contact, stop engagement), so every sub-step integrates a smooth
field, and the tangent takes each located crossing's motion with the state (the saltation
matrix, in the limit of small steps). It also integrates
``tr J`` (for the Liouville check) and counts the events of a period: damper direction switches,
tyre lift-offs and stop engagements.
"""

import math

import numpy as np

from ridechaos._numba import nb
from ridechaos.model import _layout as L
from ridechaos.model._equations import (
    accelerations,
    forces,
    out_of_range,
    small_sin_cos,
    stop_stiffness,
)


@nb.njit(forceinline=True, cache=True)
def _dspow(x, n, fast, fast_n):
    """d/dx of sign(x) |x|**n = n |x|**(n - 1)."""
    ax = abs(x)
    if fast:
        if fast_n == 2:
            return 1.5 * math.sqrt(ax)
        return 1.25 * math.sqrt(math.sqrt(ax))
    if n == 1.0:
        return 1.0
    return n * ax ** (n - 1.0)


@nb.njit(forceinline=True, cache=True)
def _spow_plain(x, n, fast, fast_n):
    ax = abs(x)
    if fast:
        if fast_n == 2:
            return x * math.sqrt(ax)
        return x * math.sqrt(math.sqrt(ax))
    if n == 1.0:
        return x
    return math.copysign(ax**n, x)


@nb.njit(cache=True)
def jacobian_rows(p, j, fast, act, y, zf, zfd, zr, zrd, jr):
    """Write ``jr[k, i] = d a_k / d y_i`` for the accelerations ``a = (x_b'', theta'', x_f'',
    x_r'')`` (4 x 8) at state ``y``; return ``(contact_f, contact_r, dd_f, dd_r, a)``: whether
    each tyre carries load, the suspension rates (their signs pick the damper rates) and the
    accelerations themselves (the same numbers as ``accelerations``)."""
    l_f = p[L.L_F, j]
    l_r = p[L.L_R, j]
    sth, cth = small_sin_cos(y[2])
    d_f = y[0] - l_f * sth - y[4]
    d_r = y[0] + l_r * sth - y[6]
    dd_f = y[1] - l_f * cth * y[3] - y[5]
    dd_r = y[1] + l_r * cth * y[3] - y[7]
    e_f = y[4] - zf
    e_r = y[6] - zr
    ed_f = y[5] - zfd
    ed_r = y[7] - zrd
    # spring stiffness dF/dD and the springs' forces (for the pitch lever's derivative)
    u_f = p[L.S_F, j] - d_f
    u_r = p[L.S_R, j] - d_r
    ks_f = p[L.K_F2, j] * _dspow(u_f, p[L.N_F2, j], fast, 2)
    ks_r = p[L.K_R2, j] * _dspow(u_r, p[L.N_R2, j], fast, 2)
    if act:  # bump and rebound stops stiffen the suspension beyond their clearances
        ks_f += stop_stiffness(p, j, d_f)
        ks_r += stop_stiffness(p, j, d_r)
    c_f = p[L.C_F2U, j] if dd_f > 0.0 else p[L.C_F2D, j]
    c_r = p[L.C_R2U, j] if dd_r > 0.0 else p[L.C_R2D, j]
    # tyres
    tc_f = p[L.T_F, j] - e_f
    tc_r = p[L.T_R, j] - e_r
    f_f, f_r, pt_f, pt_r, _, _ = forces(p, j, fast, act, y[0], y[1], y[2], y[3], y[4], y[5],
                                        y[6], y[7], zf, zfd, zr, zrd)  # fmt: skip
    inv_mb = p[L.INV_MB, j]
    inv_j = p[L.INV_J, j]
    g = p[L.G, j]
    acc = (-(f_f + f_r) * inv_mb - g, cth * (l_f * f_f - l_r * f_r) * inv_j,
           (f_f + pt_f) * p[L.INV_MF, j] - g, (f_r + pt_r) * p[L.INV_MR, j] - g)  # fmt: skip
    # a unilateral tyre off the road (or being pulled) carries no load and has no stiffness
    uni = p[L.UNILATERAL, j] > 0.0
    raw_f = p[L.K_F1, j] * _spow_plain(tc_f, p[L.N_F1, j], fast, 1) - p[L.C_F1, j] * ed_f
    raw_r = p[L.K_R1, j] * _spow_plain(tc_r, p[L.N_R1, j], fast, 1) - p[L.C_R1, j] * ed_r
    on_f = (tc_f > 0.0 and raw_f > 0.0) if uni else True
    on_r = (tc_r > 0.0 and raw_r > 0.0) if uni else True
    kt_f = p[L.K_F1, j] * _dspow(tc_f, p[L.N_F1, j], fast, 1) if on_f else 0.0
    kt_r = p[L.K_R1, j] * _dspow(tc_r, p[L.N_R1, j], fast, 1) if on_r else 0.0
    ct_f = p[L.C_F1, j] if on_f else 0.0
    ct_r = p[L.C_R1, j] if on_r else 0.0
    # dF_f/dy and dF_r/dy (suspension forces, tension positive)
    dff = np.zeros(8)
    dfr = np.zeros(8)
    # spring: F_s = -k spow(S - D): dF_s/dD = ks; damper: c D'
    dff[0] = ks_f
    dff[2] = -ks_f * l_f * cth + c_f * l_f * sth * y[3]
    dff[4] = -ks_f
    dff[1] = c_f
    dff[3] = -c_f * l_f * cth
    dff[5] = -c_f
    dfr[0] = ks_r
    dfr[2] = ks_r * l_r * cth - c_r * l_r * sth * y[3]
    dfr[6] = -ks_r
    dfr[1] = c_r
    dfr[3] = c_r * l_r * cth
    dfr[7] = -c_r
    if act:
        g0 = L.GAIN0
        g1 = L.GAIN0 + L.N_STATE
        for i in range(8):
            dff[i] -= p[g0 + i, j]
            dfr[i] -= p[g1 + i, j]
    for i in range(8):
        jr[0, i] = -(dff[i] + dfr[i]) * inv_mb
        jr[1, i] = cth * (l_f * dff[i] - l_r * dfr[i]) * inv_j
        jr[2, i] = dff[i] * p[L.INV_MF, j]
        jr[3, i] = dfr[i] * p[L.INV_MR, j]
    jr[1, 2] += -sth * (l_f * f_f - l_r * f_r) * inv_j
    # tyre contact forces: dP/dx_w = -k_t, dP/dx_w' = -c_t
    jr[2, 4] += -kt_f * p[L.INV_MF, j]
    jr[2, 5] += -ct_f * p[L.INV_MF, j]
    jr[3, 6] += -kt_r * p[L.INV_MR, j]
    jr[3, 7] += -ct_r * p[L.INV_MR, j]
    return on_f, on_r, dd_f, dd_r, acc




@nb.njit(forceinline=True, cache=True)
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


@nb.njit(cache=True)
def _stage_side(p, i, fast, act, y, zf, zfd, zr, zrd, tm, jr, k_out, dk_out, eps, yn):
    """A stage on a switching surface, seen from one side: evaluated ``eps`` (s; > 0 after
    the switch, < 0 before it) along the flow, so the field and its Jacobian are the ones of
    the side the sub-step integrates (rounding may have put the located state on either)."""
    _stage(p, i, fast, act, y, zf, zfd, zr, zrd, tm, jr, k_out, dk_out)
    for q in range(8):
        yn[q] = y[q] + eps * k_out[q]
    return _stage(p, i, fast, act, yn, zf + eps * zfd, zfd, zr + eps * zrd, zrd, tm, jr, k_out,
                  dk_out)  # fmt: skip


@nb.njit(cache=True)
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
    zfa = zf1 + slope_f * (a * dsk)
    zra = zr1 + slope_r * (a * dsk)
    zfm = zf1 + slope_f * ((0.5 * (a + b)) * dsk)
    zrm = zr1 + slope_r * ((0.5 * (a + b)) * dsk)
    zfb = zf1 + slope_f * (b * dsk)
    zrb = zr1 + slope_r * (b * dsk)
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


@nb.njit(cache=True)
def _road_rates(p, i, fast, y, zf, zfd, zr, zrd):
    """``d(wheel acceleration)/d(road height)``, front and rear: the tyre's stiffness over the
    wheel's mass, 0 for a unilateral tyre off the road."""
    tc_f = p[L.T_F, i] - (y[4] - zf)
    tc_r = p[L.T_R, i] - (y[6] - zr)
    uni = p[L.UNILATERAL, i] > 0.0
    raw_f = p[L.K_F1, i] * _spow_plain(tc_f, p[L.N_F1, i], fast, 1) - p[L.C_F1, i] * (y[5] - zfd)
    raw_r = p[L.K_R1, i] * _spow_plain(tc_r, p[L.N_R1, i], fast, 1) - p[L.C_R1, i] * (y[7] - zrd)
    on_f = (tc_f > 0.0 and raw_f > 0.0) if uni else True
    on_r = (tc_r > 0.0 and raw_r > 0.0) if uni else True
    kf = p[L.K_F1, i] * _dspow(tc_f, p[L.N_F1, i], fast, 1) * p[L.INV_MF, i] if on_f else 0.0
    kr = p[L.K_R1, i] * _dspow(tc_r, p[L.N_R1, i], fast, 1) * p[L.INV_MR, i] if on_r else 0.0
    return kf, kr


@nb.njit(cache=True)
def _substep_ends(p, i, fast, act, y, a, b, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
                  side_start, side_end, out_da, out_db, jr, ks, dd, ys, yn):  # fmt: skip
    """How the end state of the sub-step ``a -> b`` (as :func:`_substep`, same one-sided
    stages) moves with its two ends, the start state held: ``out_da = d y_end / d a``,
    ``out_db = d y_end / d b`` (per unit fraction of the step), through the stages: the stage
    times move with the ends (the road under the tyres with them), the stage offsets with the
    length. ``ks`` (4, 8), ``dd`` (2, 4, 8), ``ys``, ``yn`` (8) are scratch."""
    hs = (b - a) * h
    eps = 1e-9 * hs
    for s in range(4):
        frac = a if s == 0 else (b if s == 3 else 0.5 * (a + b))
        dt_a = 1.0 if s == 0 else (0.0 if s == 3 else 0.5)
        dt_b = 1.0 - dt_a
        coef = 0.0 if s == 0 else (hs if s == 3 else 0.5 * hs)
        dcoef = 0.0 if s == 0 else (h if s == 3 else 0.5 * h)  # d coef / db = -d coef / da
        for q in range(8):
            ys[q] = y[q] + (coef * ks[s - 1, q] if s > 0 else 0.0)
        zf = zf1 + slope_f * (frac * dsk)
        zr = zr1 + slope_r * (frac * dsk)
        side = eps if (s == 0 and side_start) else (-eps if (s == 3 and side_end) else 0.0)
        acc = jacobian_rows(p, i, fast, act, ys, zf, zfd, zr, zrd, jr)[4]
        if side != 0.0:  # on a switch: seen from the sub-step's own side, as in _stage_side
            yn[0], yn[2], yn[4], yn[6] = ys[1], ys[3], ys[5], ys[7]
            yn[1], yn[3], yn[5], yn[7] = acc[0], acc[1], acc[2], acc[3]
            for q in range(8):
                ys[q] = ys[q] + side * yn[q]
            zf += side * zfd
            zr += side * zrd
            acc = jacobian_rows(p, i, fast, act, ys, zf, zfd, zr, zrd, jr)[4]
        ks[s, 0], ks[s, 2], ks[s, 4], ks[s, 6] = ys[1], ys[3], ys[5], ys[7]
        ks[s, 1], ks[s, 3], ks[s, 5], ks[s, 7] = acc[0], acc[1], acc[2], acc[3]
        rf, rr = _road_rates(p, i, fast, ys, zf, zfd, zr, zrd)
        for x in range(2):  # 0: d/da, 1: d/db
            sg = -1.0 if x == 0 else 1.0
            dtx = dt_a if x == 0 else dt_b
            for q in range(8):  # d(stage point)/dx, kept in yn
                yn[q] = (sg * dcoef * ks[s - 1, q] + coef * dd[x, s - 1, q]) if s > 0 else 0.0
            for r in range(4):
                dd[x, s, 2 * r] = yn[2 * r + 1]
                acc_r = 0.0
                for q in range(8):
                    acc_r += jr[r, q] * yn[q]
                dd[x, s, 2 * r + 1] = acc_r
            dd[x, s, 5] += rf * slope_f * dsk * dtx
            dd[x, s, 7] += rr * slope_r * dsk * dtx
    h6 = hs / 6.0
    for q in range(8):
        sk = ks[0, q] + 2.0 * (ks[1, q] + ks[2, q]) + ks[3, q]
        out_da[q] = -h / 6.0 * sk + h6 * (dd[0, 0, q] + 2.0 * (dd[0, 1, q] + dd[0, 2, q]) + dd[0, 3, q])
        out_db[q] = h / 6.0 * sk + h6 * (dd[1, 0, q] + 2.0 * (dd[1, 1, q] + dd[1, 2, q]) + dd[1, 3, q])


@nb.njit(cache=True)
def _switch_gradient(p, i, fast, kk, y, zf, zfd, zr, zrd, rate_f, rate_r, gv):
    """The gradient ``gv`` (8,) of switching function ``kk`` (:func:`switch_values`) in the
    state, and its rate per unit fraction of the step through the road (``rate_f, rate_r``:
    the road's rise over the step, front and rear), returned."""
    for q in range(8):
        gv[q] = 0.0
    sth, cth = small_sin_cos(y[2])
    l_f = p[L.L_F, i]
    l_r = p[L.L_R, i]
    if kk == 0:
        gv[1], gv[2], gv[3], gv[5] = 1.0, l_f * sth * y[3], -l_f * cth, -1.0
    elif kk == 1:
        gv[1], gv[2], gv[3], gv[7] = 1.0, -l_r * sth * y[3], l_r * cth, -1.0
    elif kk == 2:
        gv[4] = -1.0
        return rate_f
    elif kk == 3:
        kt = p[L.K_F1, i] * _dspow(p[L.T_F, i] - (y[4] - zf), p[L.N_F1, i], fast, 1)
        gv[4], gv[5] = -kt, -p[L.C_F1, i]
        return kt * rate_f
    elif kk == 4:
        gv[6] = -1.0
        return rate_r
    elif kk == 5:
        kt = p[L.K_R1, i] * _dspow(p[L.T_R, i] - (y[6] - zr), p[L.N_R1, i], fast, 1)
        gv[6], gv[7] = -kt, -p[L.C_R1, i]
        return kt * rate_r
    else:  # stops: +-(d - clearance), d_f = x_b - l_f sin(theta) - x_f, d_r = x_b + l_r sin - x_r
        sgn = -1.0 if (kk == 6 or kk == 8) else 1.0
        lever = -l_f * cth if kk < 8 else l_r * cth
        gv[0], gv[2] = sgn, sgn * lever
        gv[4 if kk < 8 else 6] = -sgn
    return 0.0


@nb.njit(cache=True)
def stops_engaged(p, i, act, y):
    """Whether the front and the rear suspension are beyond a stop's clearance."""
    if not act:
        return False, False
    sth, _ = small_sin_cos(y[2])
    d_f = y[0] - p[L.L_F, i] * sth - y[4]
    d_r = y[0] + p[L.L_R, i] * sth - y[6]
    return ((-d_f - p[L.STOP_JOUNCE, i] > 0.0 or d_f - p[L.STOP_REBOUND, i] > 0.0),
            (-d_r - p[L.STOP_JOUNCE, i] > 0.0 or d_r - p[L.STOP_REBOUND, i] > 0.0))  # fmt: skip


N_SWITCH = 10  # damper rates (2), tyre compressions and raw tyre forces (4), stop overlaps (4)


@nb.njit(cache=True)
def switch_values(p, i, fast, act, y, zf, zfd, zr, zrd, g):
    """The switching functions of the half car at state ``y``: where one changes sign the
    field's derivative jumps (the damper's kink, a stop's engagement, a tyre's lift-off) or the
    field itself does (a damped tyre touching down). ``g`` (10,): rates ``D'_f, D'_r`` (only
    for asymmetric dampers), unilateral tyres' compressions and unclipped forces (front,
    front, rear, rear), the stops' overlaps (jounce, rebound; front, rear; with stops on).
    A function that cannot switch is a constant 1 (or -1)."""
    l_f = p[L.L_F, i]
    l_r = p[L.L_R, i]
    sth, cth = small_sin_cos(y[2])
    d_f = y[0] - l_f * sth - y[4]
    d_r = y[0] + l_r * sth - y[6]
    g[0] = y[1] - l_f * cth * y[3] - y[5] if p[L.C_F2U, i] != p[L.C_F2D, i] else 1.0
    g[1] = y[1] + l_r * cth * y[3] - y[7] if p[L.C_R2U, i] != p[L.C_R2D, i] else 1.0
    if p[L.UNILATERAL, i] > 0.0:
        tc_f = p[L.T_F, i] - (y[4] - zf)
        tc_r = p[L.T_R, i] - (y[6] - zr)
        g[2] = tc_f
        g[3] = p[L.K_F1, i] * _spow_plain(tc_f, p[L.N_F1, i], fast, 1) - p[L.C_F1, i] * (y[5] - zfd)
        g[4] = tc_r
        g[5] = p[L.K_R1, i] * _spow_plain(tc_r, p[L.N_R1, i], fast, 1) - p[L.C_R1, i] * (y[7] - zrd)
    else:
        g[2] = g[3] = g[4] = g[5] = 1.0
    if act:
        g[6] = -d_f - p[L.STOP_JOUNCE, i]
        g[7] = d_f - p[L.STOP_REBOUND, i]
        g[8] = -d_r - p[L.STOP_JOUNCE, i]
        g[9] = d_r - p[L.STOP_REBOUND, i]
    else:
        g[6] = g[7] = g[8] = g[9] = -1.0


@nb.njit(cache=True)
def _rhs(p, i, fast, act, y, zf, zfd, zr, zrd, out):
    a = accelerations(p, i, fast, act, y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], zf, zfd,
                      zr, zrd)  # fmt: skip
    out[0], out[1], out[2], out[3] = y[1], a[0], y[3], a[1]
    out[4], out[5], out[6], out[7] = y[5], a[2], y[7], a[3]


@nb.njit(cache=True)
def _state_substep(p, i, fast, act, y, a, b, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
                   side_start, out, k):  # fmt: skip
    """The state alone through the sub-step ``a -> b`` (as :func:`_substep`, no tangent)."""
    hs = (b - a) * h
    hh = 0.5 * hs
    zfa = zf1 + slope_f * (a * dsk)
    zra = zr1 + slope_r * (a * dsk)
    zfm = zf1 + slope_f * ((0.5 * (a + b)) * dsk)
    zrm = zr1 + slope_r * ((0.5 * (a + b)) * dsk)
    zfb = zf1 + slope_f * (b * dsk)
    zrb = zr1 + slope_r * (b * dsk)
    k1, k2, k3, k4, ys = k[0], k[1], k[2], k[3], k[4]
    _rhs(p, i, fast, act, y, zfa, zfd, zra, zrd, k1)
    if side_start:
        eps = 1e-9 * hs
        for q in range(8):
            ys[q] = y[q] + eps * k1[q]
        _rhs(p, i, fast, act, ys, zfa + eps * zfd, zfd, zra + eps * zrd, zrd, k1)
    for q in range(8):
        ys[q] = y[q] + hh * k1[q]
    _rhs(p, i, fast, act, ys, zfm, zfd, zrm, zrd, k2)
    for q in range(8):
        ys[q] = y[q] + hh * k2[q]
    _rhs(p, i, fast, act, ys, zfm, zfd, zrm, zrd, k3)
    for q in range(8):
        ys[q] = y[q] + hs * k3[q]
    _rhs(p, i, fast, act, ys, zfb, zfd, zrb, zrd, k4)
    h6 = hs / 6.0
    for q in range(8):
        out[q] = y[q] + h6 * (k1[q] + 2.0 * (k2[q] + k3[q]) + k4[q])


@nb.njit(cache=True)
def _crossing(p, i, fast, act, y, a, b, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
              side_start, kk, f_lo, f_hi, g, yt, k):  # fmt: skip
    """The fraction in ``(a, b)`` of the step at which switching function ``kk`` crosses
    zero, by the Illinois method on state sub-steps ``a -> c`` (to 1e-14 of the step)."""
    lo, hi, side = a, b, 0
    c = 0.5 * (a + b)
    for _ in range(100):
        c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < c < hi:
            c = 0.5 * (lo + hi)
        _state_substep(p, i, fast, act, y, a, c, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
                       side_start, yt, k)  # fmt: skip
        switch_values(p, i, fast, act, yt, zf1 + slope_f * (c * dsk), zfd,
                      zr1 + slope_r * (c * dsk), zrd, g)  # fmt: skip
        f = g[kk]
        if f == 0.0 or hi - lo < 1e-14:
            break
        if (f > 0.0) == (f_lo > 0.0):
            lo, f_lo = c, f
            if side == -1:
                f_hi *= 0.5
            side = -1
        else:
            hi, f_hi = c, f
            if side == 1:
                f_lo *= 0.5
            side = 1
    return c


MAX_SPLITS = 8


@nb.njit(parallel=True, cache=True)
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
    m_total = v.shape[0]
    n_sub = frac.shape[0]
    for lane in nb.prange(m_total):
        # one integer type for the lane in the typed body and in the parallel loop's (where
        # the index is unsigned): the called functions then compile for one signature, not two
        i = np.int64(lane)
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
