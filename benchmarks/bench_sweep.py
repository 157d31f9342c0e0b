"""Fixed workload: the paper's constant-speed sweep, 30-100 km/h every 0.01 km/h (7,001 speeds),
60 s transient, 300 recorded periods, 256 RK4 steps per period, default model.

Prints the wall time and the cost per RK4 step per trajectory. Compilation is done (or loaded
from the cache) before timing. Run:  python benchmarks/bench_sweep.py [--speeds N]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numba
import numpy as np

import ridechaos as rc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=7001, help="number of speeds (default 7001)")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--classified", action="store_true",
                    help="time the classified sweep (exponents, evidence, classes) instead")
    args = ap.parse_args()
    speeds = rc.kmh_to_ms(np.linspace(30.0, 100.0, args.speeds))
    numerics = rc.Numerics()  # 256 steps per period, 60 s transient, 300 periods

    t0 = time.perf_counter()
    rc.strobe_sweep(speeds[:1], numerics=rc.Numerics(transient=0.0, periods=1))
    warm = time.perf_counter() - t0

    best = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        if args.classified:
            from ridechaos.analysis import constant_sweep

            ds = constant_sweep(speeds, numerics=numerics)
        else:
            ds = rc.strobe_sweep(speeds, numerics=numerics)
        best = min(best, time.perf_counter() - t0)
    periods = ds["first_period"].values + numerics.periods - 1
    steps = int(periods.sum()) * numerics.steps_per_period
    print(f"machine        : {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, numba {numba.__version__}, {numba.get_num_threads()} threads")
    what = "classified sweep (a Lyapunov tangent per speed)" if args.classified else (
        "sections only")
    print(f"workload       : {args.speeds} speeds x (60 s + 300 periods) x 256 steps/period, "
          f"{what}")
    print(f"compile/load   : {warm:.2f} s")
    print(f"RK4 steps      : {steps:.3e}")
    print(f"wall time      : {best:.2f} s")
    print(f"ns/step/traj   : {best / steps * 1e9:.2f}  (per speed, tangent included)")
    print(f"status ok      : {int((ds['status'].values == 0).sum())} / {args.speeds}")
    import tempfile
    from pathlib import Path

    from ridechaos.io import save_dataset

    with tempfile.TemporaryDirectory() as tmp:
        raw = sum(v.nbytes for v in ds.variables.values())
        sizes = []
        for dtype in ("float64", "float32"):
            path = save_dataset(ds, Path(tmp) / f"sweep_{dtype}.nc", section_dtype=dtype)
            sizes.append(f"{dtype} {path.stat().st_size / 1e6:.1f} MB")
        print(f"file size      : {', '.join(sizes)} (in memory {raw / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
