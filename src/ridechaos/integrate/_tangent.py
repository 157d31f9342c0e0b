"""The half car's stroboscopic map with its exact derivative, batched over trajectories.

For periodic orbits (:mod:`ridechaos.orbits`): each trajectory runs ``n`` excitation periods at
constant speed over the same road table as the constant-speed kernel, and carries its 8 x 8
tangent matrix through the same RK4 stages (the variational equations of the discrete map), from
the analytic Jacobian of the accelerations. It also integrates ``tr J`` (for the Liouville
check) and counts the events of a period: damper direction switches and tyre lift-offs.
"""

import math

import numpy as np

from ridechaos._numba import nb
from ridechaos.model import _layout as L
from ridechaos.model._equations import forces, out_of_range, small_sin_cos, stop_stiffness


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


@nb.njit(parallel=True, cache=True)
def orbit_kernel(y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, n_base, n_per,
                 out_y, out_m, out_tr, out_ev, status):  # fmt: skip
    """``n_per`` excitation periods of the RK4 map from ``y0`` at constant speeds ``v``
    (``p`` is ``(N_PARAM, M)``: parameter slot first, as in a kernel block), with
    its derivative: ``out_y`` (M, 8) the end state, ``out_m`` (M, 8, 8) ``d y_end / d y0``,
    ``out_tr`` (M,) the RK4 quadrature of ``int tr J dt``, ``out_ev`` (M, 4) the events over the
    run (lift-offs front, rear; damper direction switches front, rear), ``status`` (M,) 0 ok,
    1 left the physical range. The road is the endless field in its periodic regime: period
    index ``n_base`` on, where both axles are on the humps."""
    m_total = v.shape[0]
    n_sub = frac.shape[0]
    for i in nb.prange(m_total):
        y = np.empty(8)
        for q in range(8):
            y[q] = y0[i, q]
        tm = np.eye(8)
        jr = np.empty((4, 8))
        k1, k2, k3, k4 = np.empty(8), np.empty(8), np.empty(8), np.empty(8)
        d1, d2, d3, d4 = (np.empty((8, 8)), np.empty((8, 8)), np.empty((8, 8)),
                          np.empty((8, 8)))  # fmt: skip
        ys = np.empty(8)
        ts = np.empty((8, 8))
        tr = 0.0
        ev = np.zeros(4, dtype=np.int64)
        prev_on_f, prev_on_r, prev_sf, prev_sr = True, True, 0.0, 0.0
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
                zf2 = zf1 + slope_f * (0.5 * dsk)
                zr2 = zr1 + slope_r * (0.5 * dsk)
                zf4 = zf1 + slope_f * dsk
                zr4 = zr1 + slope_r * dsk
                zfd = slope_f * v[i]
                zrd = slope_r * v[i]
                h = frac[k] * dt
                hh = 0.5 * h
                on_f, on_r, ddf, ddr, t1 = _stage(p, i, fast, act, y, zf1, zfd, zr1, zrd, tm, jr,
                                                  k1, d1)  # fmt: skip
                if not first:
                    ev[0] += prev_on_f and not on_f
                    ev[1] += prev_on_r and not on_r
                    ev[2] += (ddf > 0.0) != (prev_sf > 0.0)
                    ev[3] += (ddr > 0.0) != (prev_sr > 0.0)
                first = False
                prev_on_f, prev_on_r, prev_sf, prev_sr = on_f, on_r, ddf, ddr
                for q in range(8):
                    ys[q] = y[q] + hh * k1[q]
                    for c in range(8):
                        ts[q, c] = tm[q, c] + hh * d1[q, c]
                t2 = _stage(p, i, fast, act, ys, zf2, zfd, zr2, zrd, ts, jr, k2, d2)[4]
                for q in range(8):
                    ys[q] = y[q] + hh * k2[q]
                    for c in range(8):
                        ts[q, c] = tm[q, c] + hh * d2[q, c]
                t3 = _stage(p, i, fast, act, ys, zf2, zfd, zr2, zrd, ts, jr, k3, d3)[4]
                for q in range(8):
                    ys[q] = y[q] + h * k3[q]
                    for c in range(8):
                        ts[q, c] = tm[q, c] + h * d3[q, c]
                t4 = _stage(p, i, fast, act, ys, zf4, zfd, zr4, zrd, ts, jr, k4, d4)[4]
                h6 = h / 6.0
                for q in range(8):
                    y[q] += h6 * (k1[q] + 2.0 * (k2[q] + k3[q]) + k4[q])
                    for c in range(8):
                        tm[q, c] += h6 * (d1[q, c] + 2.0 * (d2[q, c] + d3[q, c]) + d4[q, c])
                tr += h6 * (t1 + 2.0 * (t2 + t3) + t4)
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
        for q in range(4):
            out_ev[i, q] = ev[q]
