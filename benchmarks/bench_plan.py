"""Planning time for a 1 km road: five UK round-top humps 120 m apart, then 300 m of ISO 8608
class C, then flat road; the passenger car, limit 50 km/h, the default grid.

Prints the time of each stage (the batched passes at every grid speed, the dynamic programme,
the continuous check and its repairs) and the plan's figures. Run: python benchmarks/bench_plan.py
"""

import time

import ridechaos as rc
from ridechaos import road as R
from ridechaos.plan import PlanGrid, PlanLimits, plan_speed
from ridechaos.plan._planner import dp_plan, stretch_table


def main() -> None:
    humps = R.preset("uk-round-top", count=5, spacing=120.0, run_in=50.0, run_out=0.0)
    road = R.join(humps, R.iso8608("C", 300.0, seed=2, run_in=0.0),
                  R.RoadProfile([0.0, 1000.0 - humps.end - 300.0], [0.0, 0.0]))  # fmt: skip
    car = rc.vehicle_preset("passenger-car")
    limits, grid = PlanLimits(v_max_kmh=50.0), PlanGrid()
    print(f"road: {road.end:.0f} m, {road.s.size} knots; grid {grid.ds:g} m x {grid.dv_kmh:g} km/h")
    plan_speed(road.replace(s=road.s[:200], z=road.z[:200]), car, limits, grid)  # compile
    t0 = time.perf_counter()
    edges, v, energy, ok, _ = stretch_table(road, car, limits, grid)
    t1 = time.perf_counter()
    import numpy as np

    dp_plan(edges, v, energy, ok, 1.0, limits.a_max, np.full(edges.size - 1, v.max()))
    t2 = time.perf_counter()
    res = plan_speed(road, car, limits, grid)
    t3 = time.perf_counter()
    fin = res["final"]
    print(f"batched passes, {v.size} speeds x {edges.size - 1} stretches: {t1 - t0:6.2f} s")
    print(f"dynamic programme                          : {t2 - t1:6.2f} s")
    print(f"whole plan (passes, DP, smoothing, {res['repairs']} repairs, checks): {t3 - t2:6.2f} s")
    print(f"plan: {fin['time_s']:.1f} s, a_w {fin['a_w_seat']:.3f} m/s^2, VDV {fin['vdv_seat']:.3f},"
          f" peak {fin['peak_body_acceleration_g']:.3f} g, min load {fin['min_load_ratio']:.2f}, "
          f"constraints hold: {fin['all_constraints_hold']}")


if __name__ == "__main__":
    main()
