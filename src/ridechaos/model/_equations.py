"""Equations of motion of the half car as Numba kernels (SPEC section 1).

Everything here is scalar and branch-free so that a loop over trajectories vectorises:
``rk4_step`` is called inside a loop over the lanes of a block, with parameters laid out as
``p[slot, lane]``.

State order ``(x_b, x_b', theta, theta', x_f, x_f', x_r, x_r')``; SI units; positive up;
positive ``theta`` lowers the front.
"""

import math

from ridechaos._numba import CONTRACT, nb
from ridechaos.model import _layout as L

# Taylor coefficients of sin and cos; with terms to theta**15 / theta**16 the truncation error
# is below 1e-19 for |theta| <= 0.5 rad, beyond which a trajectory is declared diverged.
_S3, _S5, _S7, _S9 = -1 / 6, 1 / 120, -1 / 5040, 1 / 362880
_S11, _S13, _S15 = -1 / 39916800, 1 / 6227020800, -1 / 1307674368000
_C2, _C4, _C6, _C8 = -1 / 2, 1 / 24, -1 / 720, 1 / 40320
_C10, _C12, _C14, _C16 = -1 / 3628800, 1 / 479001600, -1 / 87178291200, 1 / 20922789888000

THETA_MAX = L.THETA_VALID  # rad; beyond it the polynomial sin/cos are not trusted
X_MAX = 1.0  # m; the default displacement limit of a vehicle (``Vehicle.x_max``)


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def small_sin_cos(x):
    """sin and cos of a pitch angle ``|x| <= 0.5`` by Taylor polynomials (vectorisable)."""
    x2 = x * x
    s = x * (1.0 + x2 * (_S3 + x2 * (_S5 + x2 * (_S7 + x2 * (_S9 + x2 * (_S11 + x2 * (
        _S13 + x2 * _S15)))))))  # fmt: skip
    c = 1.0 + x2 * (_C2 + x2 * (_C4 + x2 * (_C6 + x2 * (_C8 + x2 * (_C10 + x2 * (
        _C12 + x2 * (_C14 + x2 * _C16)))))))  # fmt: skip
    return s, c


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _spow(x, n, fast, fast_n):
    """sign(x) |x|**n. With ``fast`` (a compile-time constant at every call site) the exact
    square-root forms for n = 1.5 (``fast_n == 2``) and n = 1.25 (``fast_n == 1``)."""
    ax = abs(x)
    if fast:
        if fast_n == 2:
            return x * math.sqrt(ax)
        return x * math.sqrt(math.sqrt(ax))
    if n == 1.0:
        return x
    return math.copysign(ax**n, x)


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _dspow(x, n, fast, fast_n):
    """d/dx of sign(x) |x|**n = n |x|**(n - 1). In the fast forms it takes the same square
    roots as ``_spow`` of the same ``x``, so where both are inlined the roots are computed once."""
    ax = abs(x)
    if fast:
        if fast_n == 2:
            return 1.5 * math.sqrt(ax)
        return 1.25 * math.sqrt(math.sqrt(ax))
    if n == 1.0:
        return 1.0
    return n * ax ** (n - 1.0)


@nb.njit(fastmath=CONTRACT, cache=True)
def _stop_table(p, j, x):
    """The stop's force (N, >= 0) at compression ``x > 0`` (m): cubic Hermite between the
    table's knots, linear beyond the last."""
    n = L.N_STOP_KNOTS
    x_last = p[L.STOP_X + n - 1, j]
    if x >= x_last:
        return p[L.STOP_F + n - 1, j] + p[L.STOP_M + n - 1, j] * (x - x_last)
    i = 0
    while i < n - 2 and x >= p[L.STOP_X + i + 1, j]:
        i += 1
    x0 = p[L.STOP_X + i, j]
    hx = p[L.STOP_X + i + 1, j] - x0
    t = (x - x0) / hx
    t2 = t * t
    t3 = t2 * t
    return ((2 * t3 - 3 * t2 + 1) * p[L.STOP_F + i, j] + (t3 - 2 * t2 + t) * hx * p[L.STOP_M + i, j]
            + (-2 * t3 + 3 * t2) * p[L.STOP_F + i + 1, j]
            + (t3 - t2) * hx * p[L.STOP_M + i + 1, j])  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True)
def _stop_table_slope(p, j, x):
    """d(stop force)/d(compression) at compression ``x > 0``: the Hermite cubic's derivative."""
    n = L.N_STOP_KNOTS
    x_last = p[L.STOP_X + n - 1, j]
    if x >= x_last:
        return p[L.STOP_M + n - 1, j]
    i = 0
    while i < n - 2 and x >= p[L.STOP_X + i + 1, j]:
        i += 1
    x0 = p[L.STOP_X + i, j]
    hx = p[L.STOP_X + i + 1, j] - x0
    t = (x - x0) / hx
    t2 = t * t
    return ((6 * t2 - 6 * t) * (p[L.STOP_F + i, j] - p[L.STOP_F + i + 1, j]) / hx
            + (3 * t2 - 4 * t + 1) * p[L.STOP_M + i, j]
            + (3 * t2 - 2 * t) * p[L.STOP_M + i + 1, j])  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True)
def stop_stiffness(p, j, d):
    """d(stop force on the suspension, tension positive)/dD at extension ``d``: 0 inside the
    clearances (the Jacobian of the orbit tools adds it to the spring's)."""
    over_j = -d - p[L.STOP_JOUNCE, j]
    over_r = d - p[L.STOP_REBOUND, j]
    if over_j > 0.0:
        return _stop_table_slope(p, j, over_j)
    if over_r > 0.0:
        return _stop_table_slope(p, j, over_r)
    return 0.0


@nb.njit(fastmath=CONTRACT, cache=True)
def _stop(p, j, d):
    """Bump- and rebound-stop force on the suspension (tension positive) at extension ``d``
    from the static position: a compression beyond ``stop_jounce`` pushes body and wheel
    apart, an extension beyond ``stop_rebound`` pulls them together."""
    over_j = -d - p[L.STOP_JOUNCE, j]
    over_r = d - p[L.STOP_REBOUND, j]
    if over_j > 0.0:
        return -_stop_table(p, j, over_j)
    if over_r > 0.0:
        return _stop_table(p, j, over_r)
    return 0.0


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def forces(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd):
    """Suspension forces ``F_f, F_r`` (tension positive), tyre forces ``P_f, P_r`` (pushing
    the wheel up) and ``sin, cos`` of the pitch: SPEC section 1.

    ``zf, zr`` are the road heights under the front and rear wheel (m), ``zfd, zrd`` their
    time rates (m/s). ``p[:, j]`` is the packed parameter vector of lane ``j``. ``fast``:
    exponents are exactly 1.25 (tyres) and 1.5 (springs); ``act``: active forces are on.
    """
    r = _force_terms(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd)
    return r[0], r[1], r[2], r[3], r[4], r[5]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _force_terms(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd):
    """:func:`forces`, followed by the intermediate terms the tangent needs: the suspension
    extensions ``d_f, d_r`` and rates ``dd_f, dd_r``, the damper rates on their sides
    ``c_f, c_r`` and the tyre compressions ``tc_f, tc_r``.

    Suspension forces ``F_f, F_r`` (tension positive), tyre forces ``P_f, P_r`` (pushing
    the wheel up) and ``sin, cos`` of the pitch: SPEC section 1.

    ``zf, zr`` are the road heights under the front and rear wheel (m), ``zfd, zrd`` their
    time rates (m/s). ``p[:, j]`` is the packed parameter vector of lane ``j``. ``fast``:
    exponents are exactly 1.25 (tyres) and 1.5 (springs); ``act``: active forces are on.
    """
    l_f = p[L.L_F, j]
    l_r = p[L.L_R, j]
    sth, cth = small_sin_cos(y2)
    # suspension extensions and their rates
    d_f = y0 - l_f * sth - y4
    d_r = y0 + l_r * sth - y6
    dd_f = y1 - l_f * cth * y3 - y5
    dd_r = y1 + l_r * cth * y3 - y7
    # tyre extensions and their rates
    e_f = y4 - zf
    e_r = y6 - zr
    ed_f = y5 - zfd
    ed_r = y7 - zrd
    # springs: -k spow(S - D), S the static compression (0 when measured from equilibrium)
    fs_f = -p[L.K_F2, j] * _spow(p[L.S_F, j] - d_f, p[L.N_F2, j], fast, 2)
    fs_r = -p[L.K_R2, j] * _spow(p[L.S_R, j] - d_r, p[L.N_R2, j], fast, 2)
    # tyres: k spow(T - e) - c e'; a unilateral tyre pushes while compressed and never pulls
    tc_f = p[L.T_F, j] - e_f
    tc_r = p[L.T_R, j] - e_r
    pt_f = p[L.K_F1, j] * _spow(tc_f, p[L.N_F1, j], fast, 1) - p[L.C_F1, j] * ed_f
    pt_r = p[L.K_R1, j] * _spow(tc_r, p[L.N_R1, j], fast, 1) - p[L.C_R1, j] * ed_r
    uni = p[L.UNILATERAL, j] > 0.0
    pu_f = max(pt_f, 0.0) if tc_f > 0.0 else 0.0
    pu_r = max(pt_r, 0.0) if tc_r > 0.0 else 0.0
    pt_f = pu_f if uni else pt_f
    pt_r = pu_r if uni else pt_r
    # asymmetric dampers: c_2u in rebound (extension, D' > 0), c_2d in compression
    # both rates loaded whatever the direction: a load inside the select would be conditional,
    # and LLVM then keeps the lane loop scalar on AVX2 (no masked loads): 3x slower there
    c_fu, c_fd = p[L.C_F2U, j], p[L.C_F2D, j]
    c_ru, c_rd = p[L.C_R2U, j], p[L.C_R2D, j]
    c_f = c_fu if dd_f > 0.0 else c_fd
    c_r = c_ru if dd_r > 0.0 else c_rd
    f_f = fs_f + c_f * dd_f
    f_r = fs_r + c_r * dd_r
    if act:  # active forces and bump stops: the general path only
        f_f += _stop(p, j, d_f)
        f_r += _stop(p, j, d_r)
        g0 = L.GAIN0
        g1 = L.GAIN0 + L.N_STATE
        f_f -= (p[g0, j] * y0 + p[g0 + 1, j] * y1 + p[g0 + 2, j] * y2 + p[g0 + 3, j] * y3
                + p[g0 + 4, j] * y4 + p[g0 + 5, j] * y5 + p[g0 + 6, j] * y6
                + p[g0 + 7, j] * y7)  # fmt: skip
        f_r -= (p[g1, j] * y0 + p[g1 + 1, j] * y1 + p[g1 + 2, j] * y2 + p[g1 + 3, j] * y3
                + p[g1 + 4, j] * y4 + p[g1 + 5, j] * y5 + p[g1 + 6, j] * y6
                + p[g1 + 7, j] * y7)  # fmt: skip
    return f_f, f_r, pt_f, pt_r, sth, cth, d_f, d_r, dd_f, dd_r, c_f, c_r, tc_f, tc_r


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def accelerations(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd):
    """Accelerations ``(x_b'', theta'', x_f'', x_r'')`` of SPEC section 1 (arguments as for
    :func:`forces`)."""
    f_f, f_r, pt_f, pt_r, sth, cth = forces(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7,
                                            zf, zfd, zr, zrd)  # fmt: skip
    return _newton_euler(p, j, f_f, f_r, pt_f, pt_r, cth, p[L.G, j])


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _newton_euler(p, j, f_f, f_r, pt_f, pt_r, cth, g):
    """Accelerations from the suspension and tyre forces; with ``g = 0`` the same map is the
    variation of the accelerations from the variations of the forces (at fixed ``cth``)."""
    l_f = p[L.L_F, j]
    l_r = p[L.L_R, j]
    a_b = -(f_f + f_r) * p[L.INV_MB, j] - g
    a_th = cth * (l_f * f_f - l_r * f_r) * p[L.INV_J, j]
    a_f = (f_f + pt_f) * p[L.INV_MF, j] - g
    a_r = (f_r + pt_r) * p[L.INV_MR, j] - g
    return a_b, a_th, a_f, a_r


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def rk4_step(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, h,
             zf1, zf2, zf3, zf4, zfd1, zfd2, zfd3, zfd4,
             zr1, zr2, zr3, zr4, zrd1, zrd2, zrd3, zrd4):  # fmt: skip
    """One classic RK4 step of length ``h`` (s).

    The road enters through its height and rate at the four stages (``1``: start, ``2`` and
    ``3``: midpoint, ``4``: end). The caller takes them from the one road piece the step lies
    on, so the input is smooth over the step and RK4 keeps its order across the road's corners.
    """
    hh = 0.5 * h
    a1, b1, c1, d1 = accelerations(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7,
                                   zf1, zfd1, zr1, zrd1)  # fmt: skip
    u0 = y0 + hh * y1
    u1 = y1 + hh * a1
    u2 = y2 + hh * y3
    u3 = y3 + hh * b1
    u4 = y4 + hh * y5
    u5 = y5 + hh * c1
    u6 = y6 + hh * y7
    u7 = y7 + hh * d1
    a2, b2, c2, d2 = accelerations(p, j, fast, act, u0, u1, u2, u3, u4, u5, u6, u7,
                                   zf2, zfd2, zr2, zrd2)  # fmt: skip
    w0 = y0 + hh * u1
    w1 = y1 + hh * a2
    w2 = y2 + hh * u3
    w3 = y3 + hh * b2
    w4 = y4 + hh * u5
    w5 = y5 + hh * c2
    w6 = y6 + hh * u7
    w7 = y7 + hh * d2
    a3, b3, c3, d3 = accelerations(p, j, fast, act, w0, w1, w2, w3, w4, w5, w6, w7,
                                   zf3, zfd3, zr3, zrd3)  # fmt: skip
    q0 = y0 + h * w1
    q1 = y1 + h * a3
    q2 = y2 + h * w3
    q3 = y3 + h * b3
    q4 = y4 + h * w5
    q5 = y5 + h * c3
    q6 = y6 + h * w7
    q7 = y7 + h * d3
    a4, b4, c4, d4 = accelerations(p, j, fast, act, q0, q1, q2, q3, q4, q5, q6, q7,
                                   zf4, zfd4, zr4, zrd4)  # fmt: skip
    h6 = h / 6.0
    return (
        y0 + h6 * (y1 + 2.0 * (u1 + w1) + q1),
        y1 + h6 * (a1 + 2.0 * (a2 + a3) + a4),
        y2 + h6 * (y3 + 2.0 * (u3 + w3) + q3),
        y3 + h6 * (b1 + 2.0 * (b2 + b3) + b4),
        y4 + h6 * (y5 + 2.0 * (u5 + w5) + q5),
        y5 + h6 * (c1 + 2.0 * (c2 + c3) + c4),
        y6 + h6 * (y7 + 2.0 * (u7 + w7) + q7),
        y7 + h6 * (d1 + 2.0 * (d2 + d3) + d4),
    )


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def accelerations_tangent(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd,
                          v0, v1, v2, v3, v4, v5, v6, v7):  # fmt: skip
    """The accelerations (as :func:`accelerations`, the same numbers) and their variation
    along the state variation ``v``: ``J(y) v`` with the branch choices of the force law at
    ``y`` (damper rate on its side, a lifted unilateral tyre's zero stiffness, stop slopes,
    active gains), the product :func:`ridechaos.integrate._jacobian.jacobian_rows` forms
    column by column. The road does not depend on the state, so it has no variation."""
    (f_f, f_r, pt_f, pt_r, sth, cth, d_f, d_r, dd_f, dd_r, c_f, c_r, tc_f,
     tc_r) = _force_terms(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr, zrd)
    acc = _newton_euler(p, j, f_f, f_r, pt_f, pt_r, cth, p[L.G, j])
    l_f = p[L.L_F, j]
    l_r = p[L.L_R, j]
    # variations of the pitch's sine and cosine, the extensions and their rates
    dsth = cth * v2
    dcth = -sth * v2
    dth_rate = dcth * y3 + cth * v3
    vd_f = v0 - l_f * dsth - v4
    vd_r = v0 + l_r * dsth - v6
    vdd_f = v1 - l_f * dth_rate - v5
    vdd_r = v1 + l_r * dth_rate - v7
    # spring stiffness dF/dD (the same roots as the forces)
    ks_f = p[L.K_F2, j] * _dspow(p[L.S_F, j] - d_f, p[L.N_F2, j], fast, 2)
    ks_r = p[L.K_R2, j] * _dspow(p[L.S_R, j] - d_r, p[L.N_R2, j], fast, 2)
    vf_f = ks_f * vd_f + c_f * vdd_f
    vf_r = ks_r * vd_r + c_r * vdd_r
    if act:
        vf_f += stop_stiffness(p, j, d_f) * vd_f
        vf_r += stop_stiffness(p, j, d_r) * vd_r
        g0 = L.GAIN0
        g1 = L.GAIN0 + L.N_STATE
        vf_f -= (p[g0, j] * v0 + p[g0 + 1, j] * v1 + p[g0 + 2, j] * v2 + p[g0 + 3, j] * v3
                 + p[g0 + 4, j] * v4 + p[g0 + 5, j] * v5 + p[g0 + 6, j] * v6
                 + p[g0 + 7, j] * v7)  # fmt: skip
        vf_r -= (p[g1, j] * v0 + p[g1 + 1, j] * v1 + p[g1 + 2, j] * v2 + p[g1 + 3, j] * v3
                 + p[g1 + 4, j] * v4 + p[g1 + 5, j] * v5 + p[g1 + 6, j] * v6
                 + p[g1 + 7, j] * v7)  # fmt: skip
    # tyres: dP = -k_t dx_w - c_t dx_w'; a unilateral tyre that carries no load has neither
    # (a tyre that can lift off and carries no load: its force is the clipped zero)
    lifts = p[L.UNILATERAL, j] > 0.0
    on_f = pt_f > 0.0 if lifts else True
    on_r = pt_r > 0.0 if lifts else True
    vp_f = -p[L.K_F1, j] * _dspow(tc_f, p[L.N_F1, j], fast, 1) * v4 - p[L.C_F1, j] * v5
    vp_r = -p[L.K_R1, j] * _dspow(tc_r, p[L.N_R1, j], fast, 1) * v6 - p[L.C_R1, j] * v7
    vp_f = vp_f if on_f else 0.0
    vp_r = vp_r if on_r else 0.0
    va = _newton_euler(p, j, vf_f, vf_r, vp_f, vp_r, cth, 0.0)
    # the pitch lever turns with the body: d(cos) (l_f F_f - l_r F_r) / J
    va_th = va[1] + dcth * (l_f * f_f - l_r * f_r) * p[L.INV_J, j]
    return acc[0], acc[1], acc[2], acc[3], va[0], va_th, va[2], va[3]


# The same function called, not inlined: the stage function of the tangent's general path
# (other exponents, stops, active forces). Four inlined copies of it in the constant-speed
# kernel took 20 s of the first compile, and that path runs scalar anyway (``ax**n``, stops).
@nb.njit(fastmath=CONTRACT, cache=True)
def _accelerations_tangent_called(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr,
                                  zrd, v0, v1, v2, v3, v4, v5, v6, v7):  # fmt: skip
    return accelerations_tangent(p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf, zfd, zr,
                                 zrd, v0, v1, v2, v3, v4, v5, v6, v7)  # fmt: skip


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def rk4_tangent_step(acc, p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7,
                     v0, v1, v2, v3, v4, v5, v6, v7, h,
                     zf1, zf2, zf4, zfd, zr1, zr2, zr4, zrd):  # fmt: skip
    """One RK4 step (the same numbers as :func:`rk4_step` on a road piece of constant slope:
    ``zfd, zrd`` at every stage) and the same step's tangent map applied to ``v``: the
    variational equations of the discrete map, carried through the same stages. Returns the
    16 numbers ``(y', v')``. The tangent costs no square roots of its own (``_dspow``).

    ``acc`` is the stage function: :func:`accelerations_tangent` (inlined) or
    ``_accelerations_tangent_called`` (the same numbers, compiled once)."""
    hh = 0.5 * h
    a1, b1, c1, d1, va1, vb1, vc1, vd1 = acc(
        p, j, fast, act, y0, y1, y2, y3, y4, y5, y6, y7, zf1, zfd, zr1, zrd,
        v0, v1, v2, v3, v4, v5, v6, v7)  # fmt: skip
    u0, u1, u2, u3 = y0 + hh * y1, y1 + hh * a1, y2 + hh * y3, y3 + hh * b1
    u4, u5, u6, u7 = y4 + hh * y5, y5 + hh * c1, y6 + hh * y7, y7 + hh * d1
    s0, s1, s2, s3 = v0 + hh * v1, v1 + hh * va1, v2 + hh * v3, v3 + hh * vb1
    s4, s5, s6, s7 = v4 + hh * v5, v5 + hh * vc1, v6 + hh * v7, v7 + hh * vd1
    a2, b2, c2, d2, va2, vb2, vc2, vd2 = acc(
        p, j, fast, act, u0, u1, u2, u3, u4, u5, u6, u7, zf2, zfd, zr2, zrd,
        s0, s1, s2, s3, s4, s5, s6, s7)  # fmt: skip
    w0, w1, w2, w3 = y0 + hh * u1, y1 + hh * a2, y2 + hh * u3, y3 + hh * b2
    w4, w5, w6, w7 = y4 + hh * u5, y5 + hh * c2, y6 + hh * u7, y7 + hh * d2
    r0, r1, r2, r3 = v0 + hh * s1, v1 + hh * va2, v2 + hh * s3, v3 + hh * vb2
    r4, r5, r6, r7 = v4 + hh * s5, v5 + hh * vc2, v6 + hh * s7, v7 + hh * vd2
    a3, b3, c3, d3, va3, vb3, vc3, vd3 = acc(
        p, j, fast, act, w0, w1, w2, w3, w4, w5, w6, w7, zf2, zfd, zr2, zrd,
        r0, r1, r2, r3, r4, r5, r6, r7)  # fmt: skip
    q0, q1, q2, q3 = y0 + h * w1, y1 + h * a3, y2 + h * w3, y3 + h * b3
    q4, q5, q6, q7 = y4 + h * w5, y5 + h * c3, y6 + h * w7, y7 + h * d3
    t0, t1, t2, t3 = v0 + h * r1, v1 + h * va3, v2 + h * r3, v3 + h * vb3
    t4, t5, t6, t7 = v4 + h * r5, v5 + h * vc3, v6 + h * r7, v7 + h * vd3
    a4, b4, c4, d4, va4, vb4, vc4, vd4 = acc(
        p, j, fast, act, q0, q1, q2, q3, q4, q5, q6, q7, zf4, zfd, zr4, zrd,
        t0, t1, t2, t3, t4, t5, t6, t7)  # fmt: skip
    h6 = h / 6.0
    return (
        y0 + h6 * (y1 + 2.0 * (u1 + w1) + q1),
        y1 + h6 * (a1 + 2.0 * (a2 + a3) + a4),
        y2 + h6 * (y3 + 2.0 * (u3 + w3) + q3),
        y3 + h6 * (b1 + 2.0 * (b2 + b3) + b4),
        y4 + h6 * (y5 + 2.0 * (u5 + w5) + q5),
        y5 + h6 * (c1 + 2.0 * (c2 + c3) + c4),
        y6 + h6 * (y7 + 2.0 * (u7 + w7) + q7),
        y7 + h6 * (d1 + 2.0 * (d2 + d3) + d4),
        v0 + h6 * (v1 + 2.0 * (s1 + r1) + t1),
        v1 + h6 * (va1 + 2.0 * (va2 + va3) + va4),
        v2 + h6 * (v3 + 2.0 * (s3 + r3) + t3),
        v3 + h6 * (vb1 + 2.0 * (vb2 + vb3) + vb4),
        v4 + h6 * (v5 + 2.0 * (s5 + r5) + t5),
        v5 + h6 * (vc1 + 2.0 * (vc2 + vc3) + vc4),
        v6 + h6 * (v7 + 2.0 * (s7 + r7) + t7),
        v7 + h6 * (vd1 + 2.0 * (vd2 + vd3) + vd4),
    )


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def out_of_range(p, j, y0, y2, y4, y6):
    """True when the state left the vehicle's physical range (``Vehicle.x_max`` for the
    displacements, ``Vehicle.theta_max`` for the pitch) or is not finite."""
    xm = p[L.X_LIMIT, j]
    ok = (abs(y0) <= xm) and (abs(y2) <= p[L.THETA_LIMIT, j]) and (abs(y4) <= xm) and (
        abs(y6) <= xm)  # fmt: skip
    return not ok  # NaN fails every comparison, so it is caught here too


@nb.njit(fastmath=CONTRACT, cache=True)
def forces_along(p, fast, act, y, zf, zfd, zr, zrd, out):
    """For states ``y`` (n, 8) and road inputs (n,), write ``out[i] = (F_f, F_r, P_f, P_r,
    x_b'', theta'')``; ``p`` is (N_PARAM, 1)."""
    for i in range(y.shape[0]):
        r = forces(p, 0, fast, act, y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4], y[i, 5],
                   y[i, 6], y[i, 7], zf[i], zfd[i], zr[i], zrd[i])  # fmt: skip
        a = accelerations(p, 0, fast, act, y[i, 0], y[i, 1], y[i, 2], y[i, 3], y[i, 4],
                          y[i, 5], y[i, 6], y[i, 7], zf[i], zfd[i], zr[i], zrd[i])  # fmt: skip
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = r[0], r[1], r[2], r[3]
        out[i, 4], out[i, 5] = a[0], a[1]
