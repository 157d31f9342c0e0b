"""An independent statement of the half car's equations, written from ``docs/model.md`` alone.

Nothing here imports ridechaos: parameters arrive as a plain dict of the Table 2 symbols, the
static compressions are computed here, and the road is a plain trapezoid train. The tests use
it as an oracle for the kernels (the kernels' own reference, DOP853, calls the kernels'
``accelerations`` and so cannot see a wrong equation).
"""

from __future__ import annotations

import math

import numpy as np


def spow(x, n):
    """sign(x) |x|**n."""
    return math.copysign(abs(x) ** n, x)


def static_compressions(p):
    """(s_f, s_r, t_f, t_r) of docs/model.md, preloaded law."""
    wb = p["l_f"] + p["l_r"]
    w_f = p["m_b"] * p["g"] * p["l_r"] / wb
    w_r = p["m_b"] * p["g"] * p["l_f"] / wb
    return ((w_f / p["k_f2"]) ** (1 / p["n_f2"]), (w_r / p["k_r2"]) ** (1 / p["n_r2"]),
            ((w_f + p["m_f"] * p["g"]) / p["k_f1"]) ** (1 / p["n_f1"]),
            ((w_r + p["m_r"] * p["g"]) / p["k_r1"]) ** (1 / p["n_r1"]))  # fmt: skip


def forces(p, y, zf, zfd, zr, zrd, gains=None):
    """(F_f, F_r, P_f, P_r): suspension forces (tension positive) and tyre contact forces
    (pushing the wheel up), by the force law ``p["force_law"]``."""
    law = p["force_law"]
    xb, dxb, th, dth, xf, dxf, xr, dxr = y
    d_f = xb - p["l_f"] * math.sin(th) - xf
    d_r = xb + p["l_r"] * math.sin(th) - xr
    dd_f = dxb - p["l_f"] * math.cos(th) * dth - dxf
    dd_r = dxb + p["l_r"] * math.cos(th) * dth - dxr
    e_f, e_r = xf - zf, xr - zr
    ed_f, ed_r = dxf - zfd, dxr - zrd
    if law == "preloaded":
        s_f, s_r, t_f, t_r = static_compressions(p)
        fs_f = -p["k_f2"] * spow(s_f - d_f, p["n_f2"])
        fs_r = -p["k_r2"] * spow(s_r - d_r, p["n_r2"])
        # a tyre pushes while compressed and never pulls
        pf = max(0.0, p["k_f1"] * (t_f - e_f) ** p["n_f1"] - p["c_f1"] * ed_f) if t_f - e_f > 0 else 0.0
        pr = max(0.0, p["k_r1"] * (t_r - e_r) ** p["n_r1"] - p["c_r1"] * ed_r) if t_r - e_r > 0 else 0.0
    elif law == "equilibrium":
        fs_f = p["k_f2"] * spow(d_f, p["n_f2"])
        fs_r = p["k_r2"] * spow(d_r, p["n_r2"])
        pf = -(p["k_f1"] * spow(e_f, p["n_f1"]) + p["c_f1"] * ed_f)
        pr = -(p["k_r1"] * spow(e_r, p["n_r1"]) + p["c_r1"] * ed_r)
    elif law == "linear":
        fs_f, fs_r = p["k_f2"] * d_f, p["k_r2"] * d_r
        pf = -(p["k_f1"] * e_f + p["c_f1"] * ed_f)
        pr = -(p["k_r1"] * e_r + p["c_r1"] * ed_r)
    else:
        raise ValueError(law)
    # damper: c_2u while the suspension extends (D' > 0), c_2d while it compresses
    f_f = fs_f + (p["c_f2u"] if dd_f > 0 else p["c_f2d"]) * dd_f
    f_r = fs_r + (p["c_r2u"] if dd_r > 0 else p["c_r2d"]) * dd_r
    if gains is not None:
        f_f += -float(np.dot(gains[0], y))
        f_r += -float(np.dot(gains[1], y))
    return f_f, f_r, pf, pr


def rhs(p, y, zf, zfd, zr, zrd, gains=None):
    """dy/dt of the state (x_b, x_b', theta, theta', x_f, x_f', x_r, x_r')."""
    f_f, f_r, pf, pr = forces(p, y, zf, zfd, zr, zrd, gains)
    g = p["g"] if p["force_law"] == "preloaded" else 0.0
    th = y[2]
    a_b = (-f_f - f_r) / p["m_b"] - g
    a_th = math.cos(th) * (p["l_f"] * f_f - p["l_r"] * f_r) / p["J"]
    a_f = (f_f + pf) / p["m_f"] - g
    a_r = (f_r + pr) / p["m_r"] - g
    return np.array([y[1], a_b, y[3], a_th, y[5], a_f, y[7], a_r])


def trapezoid(s, h, S1, S2, a, n_humps=None):
    """Height and slope of the hump train at road coordinate ``s`` (first hump at s = 0)."""
    lp = S1 + S2
    if s < 0:
        return 0.0, 0.0
    k = math.floor(s / lp)
    if n_humps is not None and k >= n_humps:
        return 0.0, 0.0
    x = s - k * lp
    if x < a:
        return h * x / a, h / a
    if x < S1 - a:
        return h, 0.0
    if x < S1:
        return h * (S1 - x) / a, -h / a
    return 0.0, 0.0


def corners(h, S1, S2, a, s_lo, s_hi, n_humps=None):
    """Road coordinates in (s_lo, s_hi) where the trapezoid's slope jumps."""
    lp = S1 + S2
    out = []
    k0 = max(0, math.floor(s_lo / lp) - 1)
    k = k0
    while k * lp < s_hi:
        if n_humps is not None and k >= n_humps:
            break
        for c in (0.0, a, S1 - a, S1):
            s = k * lp + c
            if s_lo < s < s_hi:
                out.append(s)
        k += 1
    return sorted(set(out))
