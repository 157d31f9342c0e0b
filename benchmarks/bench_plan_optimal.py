"""Is the plan the optimum? On three examples, the plan (grid optimum, then its refinement on the
real pass) against a search of the brake-late family: hold the start speed, brake at a level up
to a_max (jerk at j_max in the ramps) to a crossing speed reached near each hump zone, hold it,
accelerate after, back to the start speed or, between zones, as far as the next braking allows
(the same level, jerk, crossing speed and offsets at every zone). Every
candidate is judged by the planner's own final check (``drive``: J and every constraint at every
RK4 step). The search is a grid over the family's parameters, then Nelder-Mead from its three
best admissible points.

Prints, per example: the grid plan's and the refined plan's J, time and figures, the best
admissible brake-late profile's, and whether any brake-late profile beat the plan.
Run: python benchmarks/bench_plan_optimal.py [watts|uk|paper ...]  (several minutes each)
"""

import itertools
import sys
import time

import numpy as np

import ridechaos as rc
from ridechaos import road as R
from ridechaos.plan import PlanLimits, drive, plan_speed
from ridechaos.plan._refine import dip_profile, hump_zones_merged

CAR = rc.vehicle_preset("passenger-car")
EXAMPLES = {
    "watts": (lambda: R.preset("watts", count=2, spacing=60, run_in=100), 50.0, 50.0),
    "uk": (lambda: R.preset("uk-round-top", count=4, spacing=80, run_in=80), 50.0, None),
    "paper": (lambda: R.preset("paper"), 40.0, None),
}


def brake_late(road, limits, c0, vx, A, B, b_off, e_off):
    """The family's profile: after each zone but the last the car accelerates back toward
    ``c0`` as far as the next braking allows (the highest such speed, by bisection)."""
    zones = hump_zones_merged(road, CAR)

    def make(c_mid):
        rows = [[za + b_off, zb + CAR.wheelbase + e_off, vx, A, B, c_mid] for za, zb in zones]
        rows[-1][5] = c0
        return dip_profile(rows, zones, road.start, road.end + CAR.wheelbase, c0, limits.a_max,
                           limits.jerk_max, CAR.wheelbase)  # fmt: skip

    prof = make(c0)
    if prof is not None or len(zones) == 1:
        return prof
    lo, hi = vx, c0
    if make(lo) is None:
        return None
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if make(mid) is not None else (lo, mid)
    return make(lo)


def judge(road, limits, x):
    prof = brake_late(road, limits, *x)
    if prof is None:
        return np.inf, None
    fin, _ = drive(road, CAR, *prof, limits)
    if fin["status"] != "ok" or not fin["all_constraints_hold"]:
        return np.inf, fin
    return fin["cost_J"], fin


def search(road, limits, v_start):
    vmax = rc.kmh_to_ms(limits.v_max_kmh)
    starts = [v_start] if v_start is not None else [vmax, vmax - rc.kmh_to_ms(2.5)]
    grid = itertools.product(starts, rc.kmh_to_ms(np.arange(10.0, limits.v_max_kmh - 5, 2.0)),
                             (1.5, limits.a_max), (1.5, limits.a_max), (-4.0, -1.0, 2.0),
                             (-3.0, -1.0, 0.0))  # fmt: skip
    scored = []
    for x in grid:
        j, _ = judge(road, limits, x)
        scored.append((j, x))
    scored.sort(key=lambda r: r[0])
    n = len(scored)
    from scipy.optimize import minimize

    best = scored[0]
    lo = np.array([rc.kmh_to_ms(limits.v_min_kmh)] * 2 + [0.1, 0.1, -20.0, -10.0])
    hi = np.array([vmax, vmax, limits.a_max, limits.a_max, 10.0, 10.0])
    for j0, x0 in scored[:3]:
        if not np.isfinite(j0):
            break
        fixed = v_start is not None
        n_f = [0]

        def f(y, x0=x0, fixed=fixed, n_f=n_f):
            x = np.clip(y, lo, hi)
            if fixed:
                x[0] = x0[0]
            j, _ = judge(road, limits, tuple(x))
            n_f[0] += 1
            return j if np.isfinite(j) else 1e6

        r = minimize(f, np.array(x0), method="Nelder-Mead", bounds=list(zip(lo, hi, strict=True)),
                     options={"maxfev": 150, "xatol": 1e-3, "fatol": 1e-6})  # fmt: skip
        n += n_f[0]
        if r.fun < best[0]:
            x = np.clip(r.x, lo, hi)
            if fixed:
                x[0] = x0[0]
            best = (r.fun, tuple(x))
    return best, n


def fmt(fin):
    return (f"J {fin['cost_J']:.4f}, T {fin['time_s']:.2f} s, D {fin['discomfort_D']:.4f}, "
            f"a_w {fin['a_w_seat']:.3f}, VDV {fin['vdv_seat']:.3f}, peak "
            f"{fin['peak_body_acceleration_g']:.3f} g, min load {fin['min_load_ratio']:.3f}")


def main(names) -> None:
    for name in names:
        make, vmax, v_start = EXAMPLES[name]
        road, limits = make(), PlanLimits(v_max_kmh=vmax)
        t0 = time.perf_counter()
        res = plan_speed(road, CAR, limits, v_start_kmh=v_start)
        t1 = time.perf_counter()
        ref = res["refinement"]
        print(f"== {name}: {road.name}, limit {vmax:g} km/h, start "
              f"{'free' if v_start is None else f'{v_start:g} km/h'}")
        print(f"grid plan   : {fmt(ref['grid_plan'])}")
        print(f"refined plan: {fmt(res['final'])} ({ref.get('evaluations')} passes, "
              f"accepted {ref['accepted']}; plan {t1 - t0:.0f} s)")
        (j_bl, x), n = search(road, limits, None if v_start is None else rc.kmh_to_ms(v_start))
        t2 = time.perf_counter()
        fin = judge(road, limits, x)[1] if np.isfinite(j_bl) else None
        if fin is not None:
            c0, vx, A, B, b, e = x
            print(f"brake-late  : {fmt(fin)}; start {rc.ms_to_kmh(c0):.2f} km/h, crossing "
                  f"{rc.ms_to_kmh(vx):.2f} km/h, A {A:.3f}, B {B:.3f}, brake end {b:+.2f} m, "
                  f"hold end {e:+.2f} m")  # fmt: skip
        print(f"searched {n} brake-late profiles in {t2 - t1:.0f} s; one beats the plan: "
              f"{bool(np.isfinite(j_bl) and j_bl < res['final']['cost_J'])} "
              f"(plan J - best brake-late J = {res['final']['cost_J'] - j_bl:+.3e}; plan J "
              f"{res['final']['cost_J']!r}, brake-late J {j_bl!r})")
        sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:] or list(EXAMPLES))
