"""Constant-speed passes over many roads at once: one trajectory per (road, speed) pair.

``road_kernel`` (``integrate/_path.py``) drives many speeds over one road; a map's bumps are many
roads. This kernel runs ``integrate_one``, the same RK4 path with its steps split at every knot,
for each trajectory ``j`` over its own road, row ``road_of[j]`` of a table of packed profiles
(``RoadProfile.pack()``, padded at the end: the kernel reads a profile's knot count from it), so
that all the passes of a search run in one parallel call.
"""

import numpy as np

from ridechaos._numba import CONTRACT, nb
from ridechaos.integrate._path import integrate_one
from ridechaos.model import _layout as L


@nb.njit(fastmath=CONTRACT, parallel=True, cache=True)
def roads_kernel(y0, p, fast, act, roads, road_of, wheelbase, start, v, t_end, dt, tol,
                 rec_every, hist_t, hist_s, hist_v, hist_y, n_hist, final, status):  # fmt: skip
    """``M`` constant-speed runs, run ``j`` at ``v[j]`` (m/s) over the profile
    ``roads[road_of[j]]`` from front-axle position ``start[j]`` (m) for ``t_end[j]`` s in steps
    ``dt[j]``, a sample every ``rec_every[j]`` steps into row ``j`` of ``hist_*``.

    ``y0`` (M, 8), ``p`` (M, N_PARAM); ``hist_t``, ``hist_s``, ``hist_v`` (M, n) and ``hist_y``
    (M, n, 8) receive the histories, ``n_hist`` (M,) their lengths, ``final`` (M, 8) the last
    states and ``status`` (M,) 0 (ok) or 1 (diverged)."""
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
        st, nh, _ = integrate_one(y0[j], pj, fast, act, roads[road_of[j]], wheelbase, start[j],
                                  xb, cv, cs, t_end[j], dt[j], tol[j], rec_every[j], hist_t[j],
                                  hist_s[j], hist_v[j], hist_y[j], st_, st_, sy_,
                                  final[j])  # fmt: skip
        status[j] = st
        n_hist[j] = nh
