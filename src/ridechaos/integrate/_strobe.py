"""Batched constant-speed RK4 kernel with stroboscopic sampling (SPEC section 4).

Trajectories are processed in blocks of ``W`` lanes; the loop over the lanes of a block is the
innermost loop and every lane's RK4 step is computed in registers, so the compiler vectorises
across trajectories. A block's states are stored variable first, ``y[q, lane]``, like its
parameters ``pb[slot, lane]``, so the vector loads and stores are contiguous (lane first cost
1.5x: 21.8 against 14.8 ns per step). The lane loop is inlined by LLVM (``forceinline``), not
by Numba's own inliner, which took a minute of the first-run compile. Blocks run in parallel
over the cores. Memory holds only the recorded samples: it grows with trajectories x recorded
periods, never with steps.
"""

import math

import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.model import _layout as L
from ridechaos.model._equations import (
    _accelerations_tangent_called,
    accelerations_tangent,
    out_of_range,
    rk4_step,
    rk4_tangent_step,
)

W = 32  # lanes per block
# The lane loop's vector body takes 4 doubles (ymm) per step here; lanes past a multiple of it
# run in its scalar remainder, each about as costly as a whole vector step, so the kernels
# advance whole steps (the lanes past those in use are copies, never read). Measured on the
# two-core AMD EPYC (AVX2): two quasi-static chains (4 lanes) 4.6 s as 4, 8.4 s as 8; the
# spectrum's 9 lanes 0.33 s as 9, 0.43 s as 12, 0.18 s as 16 (its loop is built with two
# interleaved vectors: 8 lanes a step).
VECTOR_LANES = 4
SPECTRUM_LANES = 16

STATUS_OK = 0
STATUS_DIVERGED = 1


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _on_field(m, nh):
    if m < 0:
        return 0.0
    if nh >= 0 and m >= nh:
        return 0.0
    return 1.0


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _paired(i, n):
    """The block that loop iteration ``i`` of ``n`` runs: 0, n-1, 1, n-2, ... The threads take
    contiguous ranges of iterations, and a block's work grows with its speeds (more periods in
    a transient of given length), so in speed order the thread with the fast half waited for
    the other: 1.6x instead of 2x on two cores. Paired, every range holds slow and fast blocks
    alike. Blocks are independent, so the results are the same bits."""
    return i // 2 if i % 2 == 0 else n - 1 - i // 2


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _advance_lanes(pb, y, vv, dtl, fk, fast, act, slope_f, slope_r, zf1, zf2, zf4, zr1, zr2, zr4,
                   nl):  # fmt: skip
    for j in range(nl):  # the block's lanes in use (W but in a last, partly filled block)
        h = fk * dtl[j]
        zfd = slope_f * vv[j]
        zrd = slope_r * vv[j]
        r = rk4_step(pb, j, fast, act,
                     y[0, j], y[1, j], y[2, j], y[3, j], y[4, j], y[5, j], y[6, j], y[7, j], h,
                     zf1, zf2, zf2, zf4, zfd, zfd, zfd, zfd,
                     zr1, zr2, zr2, zr4, zrd, zrd, zrd, zrd)  # fmt: skip
        y[0, j] = r[0]
        y[1, j] = r[1]
        y[2, j] = r[2]
        y[3, j] = r[3]
        y[4, j] = r[4]
        y[5, j] = r[5]
        y[6, j] = r[6]
        y[7, j] = r[7]


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _advance_lanes_tangent(acc, pb, y, tv, vv, dtl, fk, fast, act, slope_f, slope_r, zf1, zf2,
                           zf4, zr1, zr2, zr4, nl):  # fmt: skip
    """``_advance_lanes`` with each lane's tangent vector ``tv[:, j]`` carried along (``acc``:
    the stage function, see ``rk4_tangent_step``)."""
    for j in range(nl):
        h = fk * dtl[j]
        zfd = slope_f * vv[j]
        zrd = slope_r * vv[j]
        r = rk4_tangent_step(acc, pb, j, fast, act,
                             y[0, j], y[1, j], y[2, j], y[3, j], y[4, j], y[5, j], y[6, j],
                             y[7, j], tv[0, j], tv[1, j], tv[2, j], tv[3, j], tv[4, j],
                             tv[5, j], tv[6, j], tv[7, j], h,
                             zf1, zf2, zf4, zfd, zr1, zr2, zr4, zrd)  # fmt: skip
        y[0, j] = r[0]
        y[1, j] = r[1]
        y[2, j] = r[2]
        y[3, j] = r[3]
        y[4, j] = r[4]
        y[5, j] = r[5]
        y[6, j] = r[6]
        y[7, j] = r[7]
        tv[0, j] = r[8]
        tv[1, j] = r[9]
        tv[2, j] = r[10]
        tv[3, j] = r[11]
        tv[4, j] = r[12]
        tv[5, j] = r[13]
        tv[6, j] = r[14]
        tv[7, j] = r[15]


@nb.njit(fastmath=CONTRACT, cache=True)
def _advance_lanes_tangent_called(pb, y, tv, vv, dtl, fk, fast, act, slope_f, slope_r, zf1, zf2,
                                  zf4, zr1, zr2, zr4, nl):  # fmt: skip
    """The tangent's general path, called rather than inlined into the kernel: it runs scalar
    (``ax**n``, the stop tables), and inlined it cost the first compile 10-20 s."""
    _advance_lanes_tangent(_accelerations_tangent_called, pb, y, tv, vv, dtl, fk, fast, act,
                           slope_f, slope_r, zf1, zf2, zf4, zr1, zr2, zr4, nl)  # fmt: skip


@nb.njit(fastmath=CONTRACT, forceinline=True, cache=True)
def _road_stage(k, n, frac, zf, sf, zr, sr, foff, roff, ds, nh):
    """Road input of sub-step ``k`` of period ``n``: slopes and the heights at its start,
    midpoint and end, each axle switched off outside the hump field (``strobe_kernel`` has the
    same lines written out in its hot loop)."""
    fa = _on_field(n + foff[k], nh)
    ra = _on_field(n + roff[k], nh)
    dsk = frac[k] * ds
    slope_f = fa * sf[k]
    slope_r = ra * sr[k]
    zf1 = fa * zf[k]
    zr1 = ra * zr[k]
    return (slope_f, slope_r, zf1, zf1 + slope_f * (0.5 * dsk), zf1 + slope_f * dsk,
            zr1, zr1 + slope_r * (0.5 * dsk), zr1 + slope_r * dsk)  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True, nogil=True)
def _strobe_block(b, y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, nh, n0, n_rec,
                  lyap, scale, section, final, status, stretch, general):  # fmt: skip
    """Block ``b`` of ``strobe_kernel`` (its lanes ``b W ...``). A function of its own, called
    in the kernel's parallel loop: Numba's parallel passes then see a loop of one call instead
    of this body, which they took most of the kernel's compile on."""
    m_total = v.shape[0]
    per_block = W
    n_sub = frac.shape[0]
    n_win = n0.shape[1]
    pb = np.empty((L.N_PARAM, W))
    y = np.empty((L.N_STATE, W))
    tv = np.empty((L.N_STATE, W))
    vv = np.empty(W)
    dtl = np.empty(W)
    first = np.empty((n_win, W), dtype=np.int64)
    alive = np.ones(W, dtype=np.bool_)
    n_last = 0
    # lanes [0, u) carry this block's u trajectories (with lyap, each with its tangent)
    u = min(per_block, m_total - b * per_block)
    nl = u
    # advance whole vector steps (see VECTOR_LANES)
    n_adv = -(-nl // VECTOR_LANES) * VECTOR_LANES
    for j in range(W):
        idx = b * per_block + min(j, u - 1)
        for q in range(L.N_PARAM):
            pb[q, j] = p[idx, q]
        for q in range(L.N_STATE):
            y[q, j] = y0[idx, q]
            tv[q, j] = scale[q] / math.sqrt(L.N_STATE)
        vv[j] = v[idx]
        dtl[j] = ds / v[idx]
        for w in range(n_win):
            first[w, j] = n0[idx, w]
            n_last = max(n_last, n0[idx, w] + n_rec - 1)
    for n in range(n_last + 1):
        for w in range(n_win):
            for j in range(u):
                idx = b * per_block + j
                m = n - first[w, j]
                if idx < m_total and 0 <= m < n_rec:
                    for q in range(L.N_STATE):
                        section[w, idx, m, q] = y[q, j] if alive[j] else np.nan
                    if m == n_rec - 1:
                        for q in range(L.N_STATE):
                            final[w, idx, q] = y[q, j] if alive[j] else np.nan
                        status[w, idx] = STATUS_OK if alive[j] else STATUS_DIVERGED
        if n == n_last:
            break
        for k in range(n_sub):
            fk = frac[k]
            fa = _on_field(n + foff[k], nh)
            ra = _on_field(n + roff[k], nh)
            dsk = fk * ds
            slope_f = fa * sf[k]
            slope_r = ra * sr[k]
            zf1 = fa * zf[k]
            zr1 = ra * zr[k]
            zf2 = zf1 + slope_f * (0.5 * dsk)
            zr2 = zr1 + slope_r * (0.5 * dsk)
            zf4 = zf1 + slope_f * dsk
            zr4 = zr1 + slope_r * dsk
            if general is None:  # (pruned by type: see the docstring)
                if lyap:
                    _advance_lanes_tangent(accelerations_tangent, pb, y, tv, vv, dtl, fk,
                                           True, False, slope_f, slope_r, zf1, zf2, zf4, zr1,
                                           zr2, zr4, n_adv)  # fmt: skip
                else:
                    _advance_lanes(pb, y, vv, dtl, fk, True, False, slope_f, slope_r,
                                   zf1, zf2, zf4, zr1, zr2, zr4, n_adv)  # fmt: skip
            elif lyap and fast and not act:
                _advance_lanes_tangent(accelerations_tangent, pb, y, tv, vv, dtl, fk, True,
                                       False, slope_f, slope_r, zf1, zf2, zf4, zr1, zr2, zr4,
                                       n_adv)  # fmt: skip
            elif lyap:
                _advance_lanes_tangent_called(pb, y, tv, vv, dtl, fk, fast, act, slope_f,
                                              slope_r, zf1, zf2, zf4, zr1, zr2, zr4,
                                              n_adv)  # fmt: skip
            elif fast and not act:  # the common case, with constant flags: vectorises
                _advance_lanes(pb, y, vv, dtl, fk, True, False, slope_f, slope_r,
                               zf1, zf2, zf4, zr1, zr2, zr4, n_adv)  # fmt: skip
            else:
                _advance_lanes(pb, y, vv, dtl, fk, fast, act, slope_f, slope_r,
                               zf1, zf2, zf4, zr1, zr2, zr4, n_adv)  # fmt: skip
        for j in range(nl):
            if alive[j] and out_of_range(pb, j, y[0, j], y[2, j], y[4, j], y[6, j]):
                alive[j] = False
                for q in range(L.N_STATE):
                    y[q, j] = 0.0
        if lyap:
            for j in range(u):
                dist = 0.0
                for q in range(L.N_STATE):
                    dq = tv[q, j] / scale[q]
                    dist += dq * dq
                dist = math.sqrt(dist)
                idx = b * per_block + j
                good = alive[j] and 0.0 < dist < math.inf
                for w in range(n_win):
                    m = n + 1 - first[w, j]
                    if idx < m_total and 0 <= m < n_rec:
                        stretch[w, idx, m] = math.log(dist) if good else np.nan
                if good:
                    f = 1.0 / dist
                    for q in range(L.N_STATE):
                        tv[q, j] *= f
                else:  # restart a lost tangent (a diverged lane's is never read again)
                    for q in range(L.N_STATE):
                        tv[q, j] = scale[q] / math.sqrt(L.N_STATE)


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True, nogil=True)
def strobe_kernel(y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, nh, n0,
                  n_rec, lyap, scale, section, final, status, stretch, general):  # fmt: skip
    """Integrate ``M`` trajectories at constant speed; keep ``y(nT)`` for
    ``n0[i, w] <= n < n0[i, w] + n_rec`` in each of ``K`` windows ``w``.

    Windows share the run: the trajectory (and its tangent) from ``y0`` is integrated once, to
    the end of the latest window, and each window records its samples on the way, exactly what
    a run with that window alone would record (same steps, same renormalisations).

    With ``lyap``, every trajectory carries a tangent vector in its own lane: the variational
    equations of the discrete RK4 map (``rk4_tangent_step``), started along ``scale`` with
    unit length in the norm scaled by ``scale``. After each period the log of its length is
    logged and it is scaled back to unit length (Benettin's method in the tangent space). The
    trajectory's numbers are those of a run without ``lyap``; the tangent takes no square
    roots of its own, so it costs far less than the shadow trajectory it replaced (measured in
    ``docs/performance.md``).

    Parameters
    ----------
    y0 : (M, 8) initial states.      v : (M,) speeds (m/s).
    p : (M, N_PARAM) packed parameters per trajectory.
    fast, act : exponents are exactly 1.25 / 1.5 (square roots); active forces are on.
    frac, zf, sf, zr, sr, foff, roff : road table of one period (``HumpField.strobe_table``).
    ds : road advance of one step (m).   nh : number of humps (-1: endless).
    n0 : (M, K) first recorded period per trajectory and window.   n_rec : samples per window.
    lyap : bool.   scale : (8,) norm scales of the tangent's length.
    section : (K, M, n_rec, 8) out.   final : (K, M, 8) out, state at each window's last sample.
    status : (K, M) out, 0 ok, 1 diverged (by the window's last sample).
    stretch : (K, M, n_rec) out with ``lyap``: log of the tangent's growth over the period that
        ends at each sample.
    general : None for a kernel with the common path alone (``fast and not act``, which the
        caller guarantees): Numba prunes a branch on ``is None`` by the argument's type, so
        the general path's functions are not compiled at all (the first run of the paper's
        model compiles only what it runs). True: every path.
    """
    m_total = v.shape[0]
    n_blocks = (m_total + W - 1) // W
    for i_block in nb.prange(n_blocks):
        _strobe_block(_paired(i_block, n_blocks), y0, v, p, fast, act, frac, zf, sf, zr, sr,
                      foff, roff, ds, nh, n0, n_rec, lyap, scale, section, final, status,
                      stretch, general)  # fmt: skip


@nb.njit(fastmath=CONTRACT, cache=True)
def spectrum_kernel(y0, v, p, fast, act, frac, zf, sf, zr, sr, foff, roff, ds, nh, n0, n_rec,
                    scale, d0, logs, general):  # fmt: skip
    """Full Lyapunov spectrum of one constant-speed trajectory by 8 shadow lanes.

    Lane 0 carries the trajectory, lanes 1-8 shadows ``d0`` away along orthonormal directions
    (norm scaled by ``scale``). After every period the separations are re-orthonormalised by
    QR and the logs of ``|R_ii| / d0`` are written to ``logs[m, i]`` for the periods ending at
    the recorded samples ``m = n - n0``. Returns the status (0 ok, 1 diverged). ``general``: as
    in ``strobe_kernel`` (None: the common path alone is compiled).
    """
    n_sub = frac.shape[0]
    pb = np.empty((L.N_PARAM, W))
    y = np.empty((L.N_STATE, W))
    vv = np.empty(W)
    dtl = np.empty(W)
    for j in range(W):
        for q in range(L.N_PARAM):
            pb[q, j] = p[q]
        for q in range(L.N_STATE):
            y[q, j] = y0[q]
        if 1 <= j <= L.N_STATE:
            y[j - 1, j] += d0 * scale[j - 1]
        vv[j] = v
        dtl[j] = ds / v
    d = np.empty((L.N_STATE, L.N_STATE))
    # the 9 lanes in use are advanced as SPECTRUM_LANES (see VECTOR_LANES)
    nl = SPECTRUM_LANES
    for n in range(n0 + n_rec - 1):
        for k in range(n_sub):
            fk = frac[k]
            slope_f, slope_r, zf1, zf2, zf4, zr1, zr2, zr4 = _road_stage(
                k, n, frac, zf, sf, zr, sr, foff, roff, ds, nh)  # fmt: skip
            if general is None or (fast and not act):
                _advance_lanes(pb, y, vv, dtl, fk, True, False, slope_f, slope_r,
                               zf1, zf2, zf4, zr1, zr2, zr4, nl)  # fmt: skip
            else:
                _advance_lanes(pb, y, vv, dtl, fk, fast, act, slope_f, slope_r,
                               zf1, zf2, zf4, zr1, zr2, zr4, nl)  # fmt: skip
        for j in range(L.N_STATE + 1):
            if out_of_range(pb, j, y[0, j], y[2, j], y[4, j], y[6, j]):
                return STATUS_DIVERGED
        for i in range(L.N_STATE):
            for q in range(L.N_STATE):
                d[q, i] = (y[q, i + 1] - y[q, 0]) / scale[q]
        qm, rm = np.linalg.qr(d)
        m = n + 1 - n0
        for i in range(L.N_STATE):
            if 0 <= m < n_rec:
                logs[m, i] = math.log(abs(rm[i, i]) / d0)
            for q in range(L.N_STATE):
                y[q, i + 1] = y[q, 0] + d0 * qm[q, i] * scale[q]
    return STATUS_OK
