"""The constant-speed kernel against the best C kernel we can write, side by side in one run.

Fixed workload: 2,048 speeds from 30 to 100 km/h, 10 s transient + 100 recorded periods, 256 RK4
steps per period, the default model (preloaded law, exponents 1.25 / 1.5), sections out. Each
backend runs the same number of threads (Numba's), best of five rounds (each round runs every
backend once, so the machine's drift meets them alike), after a warm-up; every C
section is checked against ridechaos's. C: ``backends/halfcar.c`` (struct-of-arrays lanes,
``#pragma omp simd``) built by gcc and, where installed, clang, each at the compiler's default
vector width and at 512 bits; the compilers' vectorisation reports are printed.

The machine's limits come from ``backends/peak.c``: the fused multiply-add rate (independent
chains in the widest registers the machine has) and the square-root rate. An RK4 step of the half car is about
500 floating-point operations and 24 square roots per trajectory (counted in the C source); the
kernel's share of each limit is printed.

    python benchmarks/bench_kernel.py
"""

from __future__ import annotations

import ctypes
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from backends import common, others  # noqa: E402

FLOPS_PER_STEP = 497  # counted in halfcar.c: 4 x 99 in acc, 101 in the RK4 combinations
SQRT_PER_STEP = 24  # 4 stages x (2 springs x 1 + 2 tyres x 2)
ROUNDS = 5


def best_of(fn, n=3):
    fn()
    best = np.inf
    out = None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def vector_report(compiler, extra):
    """The compiler's one-line verdict on the lane loop of halfcar.c."""
    src = str(Path(__file__).parent / "backends" / "halfcar.c")
    if compiler == "gcc":
        cmd = ["gcc", *others.C_FLAGS, *extra, "-fopt-info-vec-optimized", "-c", src, "-o",
               os.devnull]  # fmt: skip
    else:
        cmd = [compiler, *others.C_FLAGS, *extra, "-fopenmp=libgomp", "-Rpass=loop-vectorize",
               "-c", src, "-o", os.devnull]  # fmt: skip
    text = subprocess.run(cmd, capture_output=True, text=True).stderr
    lines = [ln for ln in text.splitlines() if "vectorized" in ln and "halfcar.c:8" in ln]
    return lines[0].split(": ", 2)[-1] if lines else "lane loop NOT vectorised"


def main() -> None:
    threads = numba.get_num_threads()
    os.environ["OMP_NUM_THREADS"] = str(threads)
    w = common.make(2048, transient=10.0, periods=100)
    steps = w.steps
    from ridechaos.integrate import run_strobe

    def rc_run():
        return run_strobe(w.speeds, w.vehicle, w.road, w.numerics)[0]

    # every backend runs once per round, the rounds interleaved, best of ROUNDS each: the
    # machine's speed drifts by 10-15 % over a minute, and backends timed one after the other
    # would each meet another part of the drift
    backends = [("ridechaos (Numba)", rc_run, "")]
    missing = []
    for compiler in ("gcc", "clang"):
        if not shutil.which(compiler):
            missing.append((f"C ({compiler})", None, None, "not installed"))
            continue
        for extra in ((), ("-mprefer-vector-width=512",)):
            lib = others.build_c(compiler, extra)
            label = f"C ({compiler}{' ' + ' '.join(extra) if extra else ''})"
            backends.append((label, lambda lib=lib: others.run_c(w, lib),
                             vector_report(compiler, extra)))
    best = {label: np.inf for label, _, _ in backends}
    out = {label: fn() for label, fn, _ in backends}  # warm-up
    for _ in range(ROUNDS):
        for label, fn, _ in backends:
            t0 = time.perf_counter()
            out[label] = fn()
            best[label] = min(best[label], time.perf_counter() - t0)
    ref = out["ridechaos (Numba)"]
    t_rc = best["ridechaos (Numba)"]
    rows = [(label, best[label], common.agreement(out[label], ref) if label.startswith("C")
             else 0.0, note) for label, _, note in backends] + missing  # fmt: skip
    peak = others.build_c("gcc", ("-mprefer-vector-width=512",), source="peak.c")
    peak.fma_peak.restype = peak.sqrt_peak.restype = ctypes.c_double
    lanes, chains = peak.fma_lanes(), peak.fma_chains()
    n = 20_000_000
    t_fma, _ = best_of(lambda: peak.fma_peak(ctypes.c_long(n)))
    flops = 2 * chains * lanes * n * threads / t_fma
    n_sq = 200_000
    t_sq, _ = best_of(lambda: peak.sqrt_peak(ctypes.c_long(n_sq)))
    sqrts = 512 * n_sq * threads / t_sq

    print(f"machine  : {platform.machine()}, {os.cpu_count()} cores, {threads} threads, "
          f"numba {numba.__version__}")
    print(f"workload : {w.speeds.size} speeds x (10 s + 100 periods) x 256 steps = "
          f"{steps:.3e} RK4 steps")
    print(f"limits   : {flops / 1e9:.1f} GFLOP/s (FMA, {64 * lanes}-bit), {sqrts / 1e9:.2f} G sqrt/s; "
          f"a step's {FLOPS_PER_STEP} flops alone take {FLOPS_PER_STEP / flops * 1e9:.2f} ns, "
          f"its {SQRT_PER_STEP} square roots {SQRT_PER_STEP / sqrts * 1e9:.2f} ns")
    print(f"{'backend':40s} {'wall [s]':>9s} {'ns/step':>8s} {'x ridechaos':>11s} "
          f"{'% FMA peak':>10s} {'% sqrt':>6s} {'agreement':>9s}  vectorisation")
    best_c = None
    for label, t, agree, note in rows:
        if t is None:
            print(f"{label:40s} {'-':>9s} {'-':>8s} {'-':>11s} {'-':>10s} {'-':>6s} {'-':>9s}  {note}")
            continue
        ns = t / steps * 1e9
        share = FLOPS_PER_STEP / (ns * 1e-9) / flops * 100
        share_sq = SQRT_PER_STEP / (ns * 1e-9) / sqrts * 100
        print(f"{label:40s} {t:9.3f} {ns:8.2f} {t / t_rc:11.2f} {share:10.1f} {share_sq:6.0f} "
              f"{agree:9.1e}  {note}")
        if label.startswith("C") and (best_c is None or t < best_c[1]):
            best_c = (label, t)
    if best_c:
        print(f"ridechaos / best C ({best_c[0]}): {t_rc / best_c[1]:.2f}")


if __name__ == "__main__":
    main()
