"""The analytic Jacobian of the half car's accelerations, for the orbit tools' tangent.

``jacobian_rows`` gives ``d a_k / d y_i`` (4 x 8) with the same branch choices as the force
law (damper rate on its side, a lifted unilateral tyre's zero stiffness, stop slopes, active
gains); a test compares it with central differences of the kernel for every force law.
"""


import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.model import _layout as L
from ridechaos.model._equations import _dspow, _spow, forces, small_sin_cos, stop_stiffness


@nb.njit(fastmath=CONTRACT, cache=True)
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
    raw_f = p[L.K_F1, j] * _spow(tc_f, p[L.N_F1, j], fast, 1) - p[L.C_F1, j] * ed_f
    raw_r = p[L.K_R1, j] * _spow(tc_r, p[L.N_R1, j], fast, 1) - p[L.C_R1, j] * ed_r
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
