"""Coexisting attractors at one speed: basin sampling.

N initial states from a scrambled Sobol sequence (seeded) over a physical box around the static
equilibrium run, batched, for the transient; where the section has settled to a period-n orbit,
Newton on the stroboscopic map polishes it; the results are grouped (two runs share an attractor
when their polished sections agree to a tolerance in the scaled norm), and each group's fraction
comes with its Wilson 95 % interval. An attractor found this way must be a stable orbit (every
``|mu| < 1``), which the Newton result certifies.
"""

from __future__ import annotations

import math

import numpy as np

# half widths of the box of initial states around the static equilibrium (SI, state order)
DEFAULT_BOX = (0.03, 0.3, 0.02, 0.2, 0.02, 0.5, 0.02, 0.5)


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a binomial fraction ``k / n`` (95 % by default)."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def initial_states(samples: int, box=DEFAULT_BOX, seed: int = 0) -> np.ndarray:
    """``samples`` states from a scrambled Sobol sequence over ``[-box, box]``."""
    from scipy.stats import qmc

    if not (isinstance(samples, int | np.integer) and samples >= 1):
        raise ValueError(f"samples must be a whole number >= 1, got {samples!r}")
    half = np.asarray(box, dtype=float)
    if half.shape != (8,) or not np.all(np.isfinite(half)) or np.any(half < 0):
        raise ValueError("the box needs 8 finite half widths >= 0 (state order)")
    u = qmc.Sobol(d=8, scramble=True, seed=seed).random(int(samples))
    return (2 * u - 1) * half[None, :]


def basins(speed: float, vehicle, road, numerics, samples: int = 256, box=DEFAULT_BOX,
           seed: int = 0, n_max: int = 8, tol: float = 1e-6, progress=None) -> dict:  # fmt: skip
    """Sample the basins at ``speed`` (m/s). Returns a dict: ``starts`` (N, 8), ``label`` (N,)
    (attractor index, -1 diverged, -2 not periodic), and ``attractors``: one dict per group with
    its section point, period ``n``, multipliers' largest modulus, ``stable``, ``count``,
    ``fraction`` and its Wilson interval."""
    from ridechaos.analysis._classify import return_period, scaled_displacements, section_scales
    from ridechaos.analysis._halfcar_orbits import halfcar_orbits
    from ridechaos.integrate import strobe_sweep

    y0 = initial_states(samples, box, seed)
    m = y0.shape[0]
    v = np.full(m, float(speed))
    ds = strobe_sweep(v, vehicle, road, numerics, y0=y0)
    if progress:
        progress(1, 3)
    sec = ds["section"].values
    ok = ds["status"].values == 0
    scales = section_scales(road.h, vehicle.wheelbase)
    label = np.full(m, -2, dtype=np.int64)
    label[~ok] = -1
    periods = np.zeros(m, dtype=np.int64)
    for i in np.nonzero(ok)[0]:
        z = scaled_displacements(sec[i], scales)
        periods[i] = return_period(z[-4 * n_max:], 1e-5, n_max)
    attractors = []
    for n in sorted(set(periods[periods > 0].tolist())):
        idx = np.nonzero(ok & (periods == n))[0]
        orbits = halfcar_orbits(v[idx], vehicle, road, numerics, n=int(n), y0=sec[idx, -1])
        pts = orbits["point"].values
        conv = orbits["converged"].values
        for k, i in enumerate(idx):
            if not conv[k]:
                continue
            pk = scaled_displacements(pts[k], scales)
            for a_i, att in enumerate(attractors):
                if att["n"] == n and _same_orbit(pk, att, road, vehicle, numerics, speed, scales,
                                                 tol):  # fmt: skip
                    label[i] = a_i
                    att["count"] += 1
                    break
            else:
                attractors.append({"n": int(n), "point": pts[k], "_scaled": pk, "count": 1,
                                   "max_modulus": float(orbits["max_modulus"].values[k]),
                                   "stable": bool(orbits["stable"].values[k])})  # fmt: skip
                label[i] = len(attractors) - 1
    if progress:
        progress(3, 3)
    for att in attractors:
        att.pop("_scaled")
        att.pop("_successors", None)
        att["fraction"] = att["count"] / m
        att["interval"] = wilson_interval(att["count"], m)
    groups = {"diverged": int(np.sum(label == -1)), "not periodic": int(np.sum(label == -2))}
    return {"speed": float(speed), "starts": y0, "label": label, "attractors": attractors,
            "others": {k: {"count": c, "fraction": c / m, "interval": wilson_interval(c, m)}
                       for k, c in groups.items()}, "samples": m}  # fmt: skip


def _same_orbit(a, att, road, vehicle, numerics, speed, scales, tol) -> bool:
    """A polished period-``n`` section ``a`` (scaled displacements) belongs to attractor
    ``att`` when it equals the attractor's section point or one of its ``n - 1`` successors
    along the orbit (relative ``tol``)."""
    from ridechaos.analysis._classify import scaled_displacements

    b = att["_scaled"]
    size = 1.0 + max(float(np.max(np.abs(a))), float(np.max(np.abs(b))))
    if float(np.max(np.abs(a - b))) <= tol * size:
        return True
    n = att["n"]
    if n == 1:
        return False
    if "_successors" not in att:
        from ridechaos.integrate import strobe_sweep

        # the orbit's other section points: the map stepped from the attractor's point, on the
        # road moved on by whole periods so that both axles are on the field from t = 0
        k = int(math.ceil(vehicle.wheelbase / road.period)) + 1
        run = strobe_sweep([speed], vehicle, road.replace(start=road.start + k * road.period),
                           numerics.replace(transient=0.0, periods=n), y0=att["point"])  # fmt: skip
        att["_successors"] = scaled_displacements(run["section"].values[0, 1:], scales)
    return any(float(np.max(np.abs(s - a))) <= tol * size for s in att["_successors"])
