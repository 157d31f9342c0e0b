"""Crossing speeds for 1,000 bumps of mixed heights, lengths and shapes (the passenger car,
the default limits and grid: 0.5 km/h, coarse step 2 km/h, cap 50 km/h).

The bumps are drawn once from a fixed seed: heights uniform in 30-120 mm; shapes and lengths
as built: trapezoid speed bumps 0.3-1.0 m, circular (round-top) humps 3.0-4.5 m, cosine humps
2.0-4.0 m, parabolic humps 1.0-4.0 m, flat-top tables 4-8 m; one bump in four carries a speed
limit of 15-40 km/h. Prints the wall time (warm: the kernels compiled and a first call made
on a few bumps), the passes judged (the search's and the whole ones) and the time per pass, and
a summary of the answers.

``--reference`` times the reference path as well (``crossing_speeds(..., _reference=True)``:
every search pass integrated whole on ``roads_kernel`` and judged by ``ride``'s measures, the
search as first written), alternating with the fast one ``--rounds`` times, checks that both
give the same answers, and prints the best and median of each and their ratio.

Run: python benchmarks/bench_bumps.py [--count N] [--reference] [--rounds R]
"""

import argparse
import collections
import json
import statistics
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


def timed(todo, car, reference: bool):
    t0 = time.perf_counter()
    res = crossing_speeds(todo, car, _reference=reference)
    return time.perf_counter() - t0, res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--reference", action="store_true", help="time the reference path too")
    ap.add_argument("--rounds", type=int, default=1)
    args = ap.parse_args()
    car = rc.vehicle_preset("passenger-car")
    todo = bumps(args.count)
    crossing_speeds(todo[:5], car)  # compile and warm
    paths = [False, True] if args.reference else [False]
    if args.reference:
        crossing_speeds(todo[:5], car, _reference=True)
    walls = {p: [] for p in paths}
    answers = {}
    for _ in range(args.rounds):
        for p in paths:
            wall, res = timed(todo, car, p)
            walls[p].append(wall)
            answers[p] = res
    res = answers[False]
    scanned = sum(r["search"]["scanned"] for r in res)
    n_pass = scanned + len(res)
    for p in paths:
        w = walls[p]
        name = "reference" if p else "fast"
        print(f"{name}: {len(res)} bumps: {min(w):.1f} s wall best, {statistics.median(w):.1f} s "
              f"median of {len(w)} ({1e3 * min(w) / len(res):.1f} ms per bump, "
              f"{1e3 * min(w) / n_pass:.2f} ms per pass)")
    print(f"passes judged: {scanned} search + {len(res)} whole")
    if args.reference:
        same = json.dumps(answers[True]) == json.dumps(answers[False])
        print(f"reference / fast: {min(walls[True]) / min(walls[False]):.2f}x (best), "
              f"{statistics.median(walls[True]) / statistics.median(walls[False]):.2f}x "
              f"(median); the same answers: {'yes' if same else 'NO'}")
    speeds = np.array([np.nan if r["speed_kmh"] is None else r["speed_kmh"] for r in res])
    binding = collections.Counter(r["binding"]["name"] if r["binding"] else "none" for r in res)
    print(f"crossing speed: median {np.nanmedian(speeds):.1f} km/h, range "
          f"{np.nanmin(speeds):.1f}-{np.nanmax(speeds):.1f}, none admissible: "
          f"{int(np.sum(np.isnan(speeds)))}")
    print("binding:", ", ".join(f"{k} {v}" for k, v in binding.most_common()))


if __name__ == "__main__":
    main()
