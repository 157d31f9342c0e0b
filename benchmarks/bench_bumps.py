"""Crossing speeds for 1,000 bumps of mixed heights, lengths and shapes (the passenger car,
the default limits and grid: 0.5 km/h, coarse step 2 km/h, cap 50 km/h).

The bumps are drawn once from a fixed seed: heights uniform in 30-120 mm; shapes and lengths
as built: trapezoid speed bumps 0.3-1.0 m, circular (round-top) humps 3.0-4.5 m, cosine humps
2.0-4.0 m, parabolic humps 1.0-4.0 m, flat-top tables 4-8 m; one bump in four carries a speed
limit of 15-40 km/h. Prints the wall time (warm: the kernels compiled and a first call made
on a few bumps), the passes run, and a summary of the answers.

Run: python benchmarks/bench_bumps.py [--count N]
"""

import argparse
import collections
import time

import numpy as np

import ridechaos as rc
from ridechaos.av import BumpSpec, crossing_speeds

SHAPES = {"trapezoid": (0.3, 1.0), "circular": (3.0, 4.5), "cosine": (2.0, 4.0),
          "parabolic": (1.0, 4.0), "flat-top": (4.0, 8.0)}  # fmt: skip


def bumps(count: int, seed: int = 25) -> list[BumpSpec]:
    rng = np.random.default_rng(seed)
    names = list(SHAPES)
    out = []
    for k in range(count):
        shape = names[int(rng.integers(len(names)))]
        lo, hi = SHAPES[shape]
        limit = float(rng.uniform(15, 40)) if rng.uniform() < 0.25 else None
        out.append(BumpSpec(f"bump-{k:04d}", round(float(rng.uniform(0.03, 0.12)), 4),
                            round(float(rng.uniform(lo, hi)), 3), shape, limit))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=1000)
    args = ap.parse_args()
    car = rc.vehicle_preset("passenger-car")
    todo = bumps(args.count)
    crossing_speeds(todo[:5], car)  # compile and warm
    t0 = time.perf_counter()
    res = crossing_speeds(todo, car)
    wall = time.perf_counter() - t0
    scanned = sum(r["search"]["scanned"] for r in res)
    speeds = np.array([np.nan if r["speed_kmh"] is None else r["speed_kmh"] for r in res])
    binding = collections.Counter(r["binding"]["name"] if r["binding"] else "none" for r in res)
    print(f"{len(res)} bumps: {wall:.1f} s wall ({1e3 * wall / len(res):.1f} ms per bump), "
          f"{scanned} search passes + {len(res)} whole passes")
    print(f"crossing speed: median {np.nanmedian(speeds):.1f} km/h, range "
          f"{np.nanmin(speeds):.1f}-{np.nanmax(speeds):.1f}, none admissible: "
          f"{int(np.sum(np.isnan(speeds)))}")
    print("binding:", ", ".join(f"{k} {v}" for k, v in binding.most_common()))


if __name__ == "__main__":
    main()
