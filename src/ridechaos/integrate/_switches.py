"""The half car's switching surfaces for the orbit kernel: where the force law changes branch.

``switch_values`` evaluates the ten switching functions (damper rates, unilateral tyres'
compression and unclipped force, stop overlaps); ``_crossing`` locates where one changes sign
inside a step; ``_switch_gradient`` and ``_substep_ends`` give what the tangent needs to take a
located crossing's motion with the state (the discrete form of the saltation matrix).
"""

from ridechaos._numba import CONTRACT, nb
from ridechaos.integrate._jacobian import _dspow, jacobian_rows
from ridechaos.model import _layout as L
from ridechaos.model._equations import _spow, accelerations, small_sin_cos


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def road_at(a, b, dsk, zf1, slope_f, zr1, slope_r):
    """The road under the front and rear tyre at the start, middle and end of the sub-step
    from fraction ``a`` to ``b`` of a step over ``dsk`` of road: ``(zf_a, zr_a, zf_m, zr_m,
    zf_b, zr_b)``."""
    return (zf1 + slope_f * (a * dsk), zr1 + slope_r * (a * dsk),
            zf1 + slope_f * ((0.5 * (a + b)) * dsk), zr1 + slope_r * ((0.5 * (a + b)) * dsk),
            zf1 + slope_f * (b * dsk), zr1 + slope_r * (b * dsk))  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True)
def _road_rates(p, i, fast, y, zf, zfd, zr, zrd):
    """``d(wheel acceleration)/d(road height)``, front and rear: the tyre's stiffness over the
    wheel's mass, 0 for a unilateral tyre off the road."""
    tc_f = p[L.T_F, i] - (y[4] - zf)
    tc_r = p[L.T_R, i] - (y[6] - zr)
    uni = p[L.UNILATERAL, i] > 0.0
    raw_f = p[L.K_F1, i] * _spow(tc_f, p[L.N_F1, i], fast, 1) - p[L.C_F1, i] * (y[5] - zfd)
    raw_r = p[L.K_R1, i] * _spow(tc_r, p[L.N_R1, i], fast, 1) - p[L.C_R1, i] * (y[7] - zrd)
    on_f = (tc_f > 0.0 and raw_f > 0.0) if uni else True
    on_r = (tc_r > 0.0 and raw_r > 0.0) if uni else True
    kf = p[L.K_F1, i] * _dspow(tc_f, p[L.N_F1, i], fast, 1) * p[L.INV_MF, i] if on_f else 0.0
    kr = p[L.K_R1, i] * _dspow(tc_r, p[L.N_R1, i], fast, 1) * p[L.INV_MR, i] if on_r else 0.0
    return kf, kr


@nb.njit(fastmath=CONTRACT, cache=True)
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


@nb.njit(fastmath=CONTRACT, cache=True)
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


@nb.njit(fastmath=CONTRACT, cache=True)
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


@nb.njit(fastmath=CONTRACT, cache=True)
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
        g[3] = p[L.K_F1, i] * _spow(tc_f, p[L.N_F1, i], fast, 1) - p[L.C_F1, i] * (y[5] - zfd)
        g[4] = tc_r
        g[5] = p[L.K_R1, i] * _spow(tc_r, p[L.N_R1, i], fast, 1) - p[L.C_R1, i] * (y[7] - zrd)
    else:
        g[2] = g[3] = g[4] = g[5] = 1.0
    if act:
        g[6] = -d_f - p[L.STOP_JOUNCE, i]
        g[7] = d_f - p[L.STOP_REBOUND, i]
        g[8] = -d_r - p[L.STOP_JOUNCE, i]
        g[9] = d_r - p[L.STOP_REBOUND, i]
    else:
        g[6] = g[7] = g[8] = g[9] = -1.0


@nb.njit(fastmath=CONTRACT, cache=True)
def _rhs(p, i, fast, act, y, zf, zfd, zr, zrd, out):
    a = accelerations(p, i, fast, act, y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], zf, zfd,
                      zr, zrd)  # fmt: skip
    out[0], out[1], out[2], out[3] = y[1], a[0], y[3], a[1]
    out[4], out[5], out[6], out[7] = y[5], a[2], y[7], a[3]


@nb.njit(fastmath=CONTRACT, cache=True)
def _state_substep(p, i, fast, act, y, a, b, h, dsk, zf1, slope_f, zr1, slope_r, zfd, zrd,
                   side_start, out, k):  # fmt: skip
    """The state alone through the sub-step ``a -> b`` (as :func:`_substep`, no tangent)."""
    hs = (b - a) * h
    hh = 0.5 * hs
    zfa, zra, zfm, zrm, zfb, zrb = road_at(a, b, dsk, zf1, slope_f, zr1, slope_r)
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


@nb.njit(fastmath=CONTRACT, cache=True)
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
