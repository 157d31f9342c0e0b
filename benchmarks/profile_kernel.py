"""Where the kernel's time goes: the same 1,024-speed workload (10 s transient, 100 periods) with
one thing changed at a time. Run with NUMBA_NUM_THREADS=1 for the single-core figures.

    python benchmarks/profile_kernel.py
"""

import time

import numpy as np

import ridechaos as rc
from ridechaos.integrate import run_strobe

V = rc.kmh_to_ms(np.linspace(30.0, 100.0, 1024))
NUM = rc.Numerics(transient=10.0, periods=100)


def ns_per_step(fn):
    fn()  # compile / warm
    t0 = time.perf_counter()
    out = fn()
    wall = time.perf_counter() - t0
    n0 = out[3]
    steps = int(((n0 + NUM.periods - 1) * NUM.steps_per_period).sum())
    return wall / steps * 1e9, wall


def main():
    cases = {
        "default (exponents 1.25/1.5 by square roots)": lambda: run_strobe(V, rc.Vehicle(), numerics=NUM),
        "general power law x**n (n_f1 = 1.2500001)": lambda: run_strobe(
            V, rc.Vehicle(n_f1=1.2500001, n_r1=1.2500001), numerics=NUM),
        "with the Lyapunov tangent (per speed)": lambda: run_strobe(V, rc.Vehicle(), numerics=NUM,
                                                                     lyapunov=True),
        "linear law (no square roots)": lambda: run_strobe(V, rc.Vehicle(force_law="linear"),
                                                           numerics=NUM),
    }
    for name, fn in cases.items():
        ns, wall = ns_per_step(fn)
        print(f"{name:50s} {ns:7.1f} ns/step  ({wall:.2f} s)")
    road = rc.HumpField()
    t0 = time.perf_counter()
    for _ in range(10):
        road.strobe_table(256, rc.Vehicle().wheelbase)
    print(f"{'road table (once per sweep)':50s} {(time.perf_counter() - t0) / 10 * 1e3:7.1f} ms")
    t0 = time.perf_counter()
    rc.strobe_sweep(V, numerics=rc.Numerics(transient=0.0, periods=1))
    print(f"{'whole call with a trivial workload (overhead)':50s} "
          f"{(time.perf_counter() - t0) * 1e3:7.1f} ms")


if __name__ == "__main__":
    main()
