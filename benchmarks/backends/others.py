"""The same workload through the tools a user would pick instead of ridechaos."""

from __future__ import annotations

import ctypes
import math
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from .common import L, Workload, road_at

HERE = Path(__file__).parent


def run_ridechaos(w: Workload):
    import ridechaos as rc

    return rc.strobe_sweep(w.speeds, w.vehicle, w.road, w.numerics)["section"].values


# -- plain C ------------------------------------------------------------------------------------
# -fno-trapping-math: gcc keeps the lane loop scalar on AVX2 without it ("control flow in loop":
# it will not compute both sides of a select that might raise a floating-point exception); the
# results are the same bits, only the exception flags could differ
C_FLAGS = ["-O3", "-march=native", "-fno-math-errno", "-fno-trapping-math", "-fopenmp",
           "-shared", "-fPIC"]  # fmt: skip


def build_c(compiler: str = "gcc", extra=(), source: str = "halfcar.c") -> ctypes.CDLL:
    """Compile ``backends/<source>`` with ``compiler`` and load it. ``-fno-math-errno``: sqrt
    must not set errno, or the lane loop has a branch and stays scalar. clang links OpenMP
    through libgomp here (its own libomp is a separate package)."""
    out = Path(tempfile.mkdtemp()) / "lib.so"
    flags = list(C_FLAGS) + list(extra)
    if compiler.startswith("clang"):
        flags = [f if f != "-fopenmp" else "-fopenmp=libgomp" for f in flags]
    subprocess.run([compiler, *flags, str(HERE / source), "-o", str(out), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    if hasattr(lib, "strobe"):
        lib.strobe.restype = None
    return lib


def run_c(w: Workload, lib):
    m, t = w.speeds.size, w.table
    sec = np.zeros((m, w.numerics.periods, 8))
    y0 = np.zeros((m, 8))
    dp = ctypes.POINTER(ctypes.c_double)
    lp = ctypes.POINTER(ctypes.c_long)

    def d(a):
        return np.ascontiguousarray(a, dtype=np.float64).ctypes.data_as(dp)

    def i(a):
        return np.ascontiguousarray(a, dtype=np.int64).ctypes.data_as(lp)

    keep = [np.ascontiguousarray(x) for x in (y0, w.speeds, w.p)]
    lib.strobe(ctypes.c_long(m), d(keep[0]), d(keep[1]), d(keep[2]), ctypes.c_long(t["frac"].size),
               d(t["frac"]), d(t["zf"]), d(t["sf"]), d(t["zr"]), d(t["sr"]), i(t["foff"]),
               i(t["roff"]), ctypes.c_double(t["ds"]), ctypes.c_long(-1), i(w.n0),
               ctypes.c_long(w.numerics.periods), sec.ctypes.data_as(dp))  # fmt: skip
    return sec


# -- NumPy, vectorised over speeds ------------------------------------------------------------------
def _acc_numpy(p, y, zf, zfd, zr, zrd):
    s, c = np.sin(y[:, 2]), np.cos(y[:, 2])
    df = y[:, 0] - p[L.L_F] * s - y[:, 4]
    dr = y[:, 0] + p[L.L_R] * s - y[:, 6]
    ddf = y[:, 1] - p[L.L_F] * c * y[:, 3] - y[:, 5]
    ddr = y[:, 1] + p[L.L_R] * c * y[:, 3] - y[:, 7]
    uf, ur = p[L.S_F] - df, p[L.S_R] - dr
    fsf = -p[L.K_F2] * uf * np.sqrt(np.abs(uf))
    fsr = -p[L.K_R2] * ur * np.sqrt(np.abs(ur))
    tcf, tcr = p[L.T_F] - (y[:, 4] - zf), p[L.T_R] - (y[:, 6] - zr)
    ptf = p[L.K_F1] * tcf * np.sqrt(np.sqrt(np.abs(tcf))) - p[L.C_F1] * (y[:, 5] - zfd)
    ptr = p[L.K_R1] * tcr * np.sqrt(np.sqrt(np.abs(tcr))) - p[L.C_R1] * (y[:, 7] - zrd)
    ptf = np.where(tcf > 0, np.maximum(ptf, 0.0), 0.0)
    ptr = np.where(tcr > 0, np.maximum(ptr, 0.0), 0.0)
    ff = fsf + np.where(ddf > 0, p[L.C_F2U], p[L.C_F2D]) * ddf
    fr = fsr + np.where(ddr > 0, p[L.C_R2U], p[L.C_R2D]) * ddr
    a = np.empty((y.shape[0], 4))
    a[:, 0] = -(ff + fr) * p[L.INV_MB] - p[L.G]
    a[:, 1] = c * (p[L.L_F] * ff - p[L.L_R] * fr) * p[L.INV_J]
    a[:, 2] = (ff + ptf) * p[L.INV_MF] - p[L.G]
    a[:, 3] = (fr + ptr) * p[L.INV_MR] - p[L.G]
    return a


def _deriv(y, a):
    d = np.empty_like(y)
    d[:, 0::2] = y[:, 1::2]
    d[:, 1::2] = a
    return d


def run_numpy(w: Workload):
    p, t, v = w.p, w.table, w.speeds
    m, rec = v.size, w.numerics.periods
    y = np.zeros((m, 8))
    sec = np.zeros((m, rec, 8))
    dtl = t["ds"] / v
    n_last = int((w.n0 + rec - 1).max())
    lanes = np.arange(m)
    for n in range(n_last + 1):
        k_rec = n - w.n0
        sel = (k_rec >= 0) & (k_rec < rec)
        sec[lanes[sel], k_rec[sel]] = y[sel]
        if n == n_last:
            break
        for k in range(t["frac"].size):
            fk, dsk = t["frac"][k], t["frac"][k] * t["ds"]
            zf1, zr1 = t["zf"][k], (t["zr"][k] if n + t["roff"][k] >= 0 else 0.0)
            slf, slr = t["sf"][k], (t["sr"][k] if n + t["roff"][k] >= 0 else 0.0)
            zf2, zr2 = zf1 + slf * 0.5 * dsk, zr1 + slr * 0.5 * dsk
            zf4, zr4 = zf1 + slf * dsk, zr1 + slr * dsk
            h = (fk * dtl)[:, None]
            zfd, zrd = slf * v, slr * v
            k1 = _deriv(y, _acc_numpy(p, y, zf1, zfd, zr1, zrd))
            y2 = y + 0.5 * h * k1
            k2 = _deriv(y2, _acc_numpy(p, y2, zf2, zfd, zr2, zrd))
            y3 = y + 0.5 * h * k2
            k3 = _deriv(y3, _acc_numpy(p, y3, zf2, zfd, zr2, zrd))
            y4 = y + h * k3
            k4 = _deriv(y4, _acc_numpy(p, y4, zf4, zfd, zr4, zrd))
            y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return sec


# -- JAX on CPU: vmap over speeds of an RK4 step inside lax.scan --------------------------------------
def make_jax(w: Workload):
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    p = w.p
    t = {k: jnp.asarray(w.table[k]) for k in ("frac", "zf", "sf", "zr", "sr", "roff")}
    ds = w.table["ds"]

    def acc(y, zf, zfd, zr, zrd):
        s, c = jnp.sin(y[2]), jnp.cos(y[2])
        df = y[0] - p[L.L_F] * s - y[4]
        dr = y[0] + p[L.L_R] * s - y[6]
        ddf = y[1] - p[L.L_F] * c * y[3] - y[5]
        ddr = y[1] + p[L.L_R] * c * y[3] - y[7]
        uf, ur = p[L.S_F] - df, p[L.S_R] - dr
        fsf = -p[L.K_F2] * uf * jnp.sqrt(jnp.abs(uf))
        fsr = -p[L.K_R2] * ur * jnp.sqrt(jnp.abs(ur))
        tcf, tcr = p[L.T_F] - (y[4] - zf), p[L.T_R] - (y[6] - zr)
        ptf = p[L.K_F1] * tcf * jnp.sqrt(jnp.sqrt(jnp.abs(tcf))) - p[L.C_F1] * (y[5] - zfd)
        ptr = p[L.K_R1] * tcr * jnp.sqrt(jnp.sqrt(jnp.abs(tcr))) - p[L.C_R1] * (y[7] - zrd)
        ptf = jnp.where(tcf > 0, jnp.maximum(ptf, 0.0), 0.0)
        ptr = jnp.where(tcr > 0, jnp.maximum(ptr, 0.0), 0.0)
        ff = fsf + jnp.where(ddf > 0, p[L.C_F2U], p[L.C_F2D]) * ddf
        fr = fsr + jnp.where(ddr > 0, p[L.C_R2U], p[L.C_R2D]) * ddr
        a = jnp.stack([-(ff + fr) * p[L.INV_MB] - p[L.G], c * (p[L.L_F] * ff - p[L.L_R] * fr) * p[L.INV_J],
                       (ff + ptf) * p[L.INV_MF] - p[L.G], (fr + ptr) * p[L.INV_MR] - p[L.G]])
        return jnp.stack([y[1], a[0], y[3], a[1], y[5], a[2], y[7], a[3]])

    def substep(y, v, n, k):
        fk, dsk = t["frac"][k], t["frac"][k] * ds
        on_r = (n + t["roff"][k]) >= 0
        zf1, slf = t["zf"][k], t["sf"][k]
        zr1, slr = jnp.where(on_r, t["zr"][k], 0.0), jnp.where(on_r, t["sr"][k], 0.0)
        h = fk * ds / v
        zfd, zrd = slf * v, slr * v
        k1 = acc(y, zf1, zfd, zr1, zrd)
        k2 = acc(y + 0.5 * h * k1, zf1 + slf * 0.5 * dsk, zfd, zr1 + slr * 0.5 * dsk, zrd)
        k3 = acc(y + 0.5 * h * k2, zf1 + slf * 0.5 * dsk, zfd, zr1 + slr * 0.5 * dsk, zrd)
        k4 = acc(y + h * k3, zf1 + slf * dsk, zfd, zr1 + slr * dsk, zrd)
        return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    vsub = jax.vmap(substep, in_axes=(0, 0, None, None))
    n_sub = w.table["frac"].size

    def period(y, n, v):
        def body(yy, k):
            return vsub(yy, v, n, k), None

        y, _ = jax.lax.scan(body, y, jnp.arange(n_sub))
        return y

    def run(v, n_last):
        def body(y, n):
            return period(y, n, v), y

        _, states = jax.lax.scan(body, jnp.zeros((v.shape[0], 8)), jnp.arange(n_last + 1))
        return states

    def call(w2: Workload):
        n_last = int((w2.n0 + w2.numerics.periods - 1).max())
        states = np.asarray(run_jit(jnp.asarray(w2.speeds), n_last).block_until_ready())
        idx = w2.n0[:, None] + np.arange(w2.numerics.periods)[None, :]
        return states[idx, np.arange(w2.speeds.size)[:, None]]

    run_jit = jax.jit(run, static_argnums=1)
    return call


# -- scipy solve_ivp, one trajectory at a time ----------------------------------------------------
def run_solve_ivp(w: Workload, indices, method="DOP853", rtol=1e-8, atol=1e-11):
    from scipy.integrate import solve_ivp

    p, road, wb = w.p, w.road, w.vehicle.wheelbase
    out = []
    for i in indices:
        v = float(w.speeds[i])
        T = road.period / v

        def f(t, y, v=v):
            zf, sf = road_at(v * t, road)
            zr, sr = road_at(v * t - wb, road)
            s, c = math.sin(y[2]), math.cos(y[2])
            df = y[0] - p[L.L_F] * s - y[4]
            dr = y[0] + p[L.L_R] * s - y[6]
            ddf = y[1] - p[L.L_F] * c * y[3] - y[5]
            ddr = y[1] + p[L.L_R] * c * y[3] - y[7]
            uf, ur = p[L.S_F] - df, p[L.S_R] - dr
            fsf, fsr = -p[L.K_F2] * uf * math.sqrt(abs(uf)), -p[L.K_R2] * ur * math.sqrt(abs(ur))
            tcf, tcr = p[L.T_F] - (y[4] - zf), p[L.T_R] - (y[6] - zr)
            ptf = p[L.K_F1] * tcf * abs(tcf) ** 0.25 - p[L.C_F1] * (y[5] - sf * v)
            ptr = p[L.K_R1] * tcr * abs(tcr) ** 0.25 - p[L.C_R1] * (y[7] - sr * v)
            ptf = max(ptf, 0.0) if tcf > 0 else 0.0
            ptr = max(ptr, 0.0) if tcr > 0 else 0.0
            ff = fsf + (p[L.C_F2U] if ddf > 0 else p[L.C_F2D]) * ddf
            fr = fsr + (p[L.C_R2U] if ddr > 0 else p[L.C_R2D]) * ddr
            return [y[1], -(ff + fr) * p[L.INV_MB] - p[L.G], y[3],
                    c * (p[L.L_F] * ff - p[L.L_R] * fr) * p[L.INV_J], y[5],
                    (ff + ptf) * p[L.INV_MF] - p[L.G], y[7], (fr + ptr) * p[L.INV_MR] - p[L.G]]

        t_eval = (w.n0[i] + np.arange(w.numerics.periods)) * T
        sol = solve_ivp(f, (0.0, t_eval[-1]), np.zeros(8), method=method, t_eval=t_eval,
                        rtol=rtol, atol=atol)  # fmt: skip
        out.append(sol.y.T)
    return np.array(out)


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0
