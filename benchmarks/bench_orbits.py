"""Fixed workloads, one run: one certified orbit, the full 30-100 km/h period-1 branch, and
the brute-force classified sweep they replace (default model, 15 mm humps, 256 steps/period).

- one orbit at 54.2 km/h (Newton on the stroboscopic map with its exact tangent);
- the batched orbits at every 0.01 km/h from 30 to 100 (7,001 speeds, lockstep Newton);
- the pseudo-arclength branch from 30 to 100 km/h with bifurcation detection;
- the classified sweep of the same 7,001 speeds (60 s transient + 300 periods + exponents).

Compilation is done (or loaded from the cache) before timing. Run:
    python benchmarks/bench_orbits.py [--speeds N] [--skip-sweep]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numba
import numpy as np

import ridechaos as rc
from ridechaos import analysis as an


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=7001)
    ap.add_argument("--skip-sweep", action="store_true", help="do not time the brute force")
    args = ap.parse_args()
    speeds = rc.kmh_to_ms(np.linspace(30.0, 100.0, args.speeds))
    # warm up every kernel once
    an.halfcar_orbits(speeds[:2])
    an.constant_sweep(speeds[:2], numerics=rc.Numerics(transient=0.5, periods=20))
    print(f"machine   : {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"numba {numba.__version__}, {numba.get_num_threads()} threads")
    t0 = time.perf_counter()
    orb = an.halfcar_orbit(rc.kmh_to_ms(54.2))
    t_one = time.perf_counter() - t0
    print(f"one orbit : {t_one * 1e3:8.1f} ms  (54.2 km/h: {orb.iterations} Newton iterations, "
          f"residual {orb.residual:.1e}, max|mu| {orb.max_modulus:.6f})")
    t0 = time.perf_counter()
    ds = an.halfcar_orbits(speeds)
    t_all = time.perf_counter() - t0
    print(f"batched   : {t_all:8.2f} s   ({args.speeds} speeds, all converged: "
          f"{bool(ds['converged'].all())}, max|mu| {float(ds['max_modulus'].max()):.6f}; "
          "includes the 10 s warm-up run that gives Newton its start)")
    t0 = time.perf_counter()
    br = an.continue_halfcar("speed", speeds[0], speeds[-1])
    t_branch = time.perf_counter() - t0
    print(f"branch    : {t_branch:8.2f} s   ({br.parameter.size} points, "
          f"{len(br.bifurcations)} bifurcations, stable everywhere: {bool(np.all(br.stable))})")
    if not args.skip_sweep:
        t0 = time.perf_counter()
        sw = an.constant_sweep(speeds)
        t_sweep = time.perf_counter() - t0
        n_per = sorted(set(sw["motion_class"].values))
        print(f"sweep     : {t_sweep:8.2f} s   (brute force: 60 s transient + 300 periods + "
              f"exponents; classes {n_per})")


if __name__ == "__main__":
    main()
