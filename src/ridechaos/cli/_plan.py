"""``ridechaos plan``: the speed profile to drive over a road."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import click

from ridechaos.io._files import atomic_path, check_writable, write_text

from ._options import take_vehicle, vehicle_options, with_config
from ._roads import ENVELOPE_CHOICES, ROAD_HELP, _clean, _road


@click.command()
@click.option("--road", "road_text", default="uk-round-top:count=3,spacing=60,run_in=100",
              show_default=True, help=ROAD_HELP)
@click.option("--envelope", type=click.Choice(ENVELOPE_CHOICES), default="point",
              show_default=True, help="tyre enveloping model for the road")
@click.option("--v-max", type=float, default=50.0, show_default=True, help="speed limit [km/h]")
@click.option("--v-min", type=float, default=5.0, show_default=True,
              help="lowest speed of the grid [km/h]")
@click.option("--v-start", type=float, default=None,
              help="speed at the road's start [km/h]  [default: free]")
@click.option("--a-max", type=float, default=2.0, show_default=True,
              help="largest longitudinal acceleration or deceleration [m/s^2]")
@click.option("--jerk-max", type=float, default=2.5, show_default=True,
              help="largest longitudinal jerk [m/s^3]")
@click.option("--peak-accel", type=float, default=0.5, show_default=True,
              help="largest vertical body acceleration [g]")
@click.option("--min-load", type=float, default=0.0, show_default=True,
              help="tyre load must stay above this fraction of its static value (0: no lift-off)")
@click.option("--allow-stops", is_flag=True, help="allow bump-stop contact")
@click.option("--time-weight", type=float, default=1.0, show_default=True,
              help="weight of travel time against the seat's weighted acceleration energy "
                   "[m^2/s^4]")
@click.option("--time-budget", type=float, default=None,
              help="arrive within this many seconds: the time weight is raised as far as needed")
@click.option("--ds", type=float, default=2.5, show_default=True, help="stretch length [m]")
@click.option("--dv", type=float, default=1.25, show_default=True, help="speed step [km/h]")
@click.option("--evaluate", "evaluate", type=click.Path(exists=True, dir_okay=False), default=None,
              help="judge a given speed table (CSV with t_s,v_kmh columns, e.g. speed_table.csv) "
                   "over --road under the limits: J, the figures, every constraint; plans nothing")
@click.option("--no-refine", is_flag=True,
              help="keep the grid plan: skip its refinement on the real pass")
@click.option("--refine-sweeps", type=click.IntRange(1, 20), default=3, show_default=True,
              help="most sweeps of the refinement over the hump zones (each ends early when "
                   "it gains less than 1e-6 of J)")
@click.option("--map", "map_path", type=click.Path(dir_okay=False), default=None,
              help="plan over a route through a Lanelet2 map (as Autoware writes it) with its "
                   "speed bumps in place, instead of --road; also writes trajectory.csv")  # fmt: skip
@click.option("--lanelets", default=None,
              help="the route: lanelet ids in driving order, comma-separated  [default: the "
                   "map's lanelets when they form one chain]")  # fmt: skip
@click.option("--shape", default="circular", show_default=True,
              help="hump shape of a map's bump without a `shape` tag")
@click.option("--limits", "limits_preset", type=click.Choice(["default", "autoware", "apollo"]),
              default="default", show_default=True,
              help="longitudinal limits: autoware's normal ones (1.0 m/s^2, 1.0 m/s^3) or "
                   "apollo's (4.0 m/s^2, 2.0 m/s^3: the smaller of its acceleration and "
                   "deceleration bounds) unless --a-max/--jerk-max are given")  # fmt: skip
@click.option("--no-compare", is_flag=True,
              help="skip the comparison with constant speeds and the braking recipe")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/plan",
              show_default=True, help="folder for plan.csv, speed_table.csv, plan.json, plan.png")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@vehicle_options
@with_config
def plan(road_text, envelope, v_max, v_min, v_start, a_max, jerk_max, peak_accel, min_load,
         allow_stops, time_weight, time_budget, ds, dv, evaluate, no_refine, refine_sweeps,
         map_path, lanelets, shape, limits_preset, no_compare, out, no_files, as_json,
         **vehicle_kw):  # fmt: skip
    """The speed profile to drive over a road: minimum travel time plus weighted discomfort,
    within the speed, acceleration and jerk limits, with the body's peak acceleration, the tyre
    loads and the bump stops kept in bounds, found by dynamic programming over the batched
    nonlinear simulation, refined on the real pass and checked by one continuous simulation of
    the whole pass at every RK4 step. With --evaluate TABLE, judge a given profile instead."""
    from ridechaos.plan import NoAdmissiblePlan, PlanGrid, PlanLimits, plan_speed

    from ._options import given

    preset_limits = {"default": None, "autoware": (1.0, 1.0), "apollo": (4.0, 2.0)}[limits_preset]
    if preset_limits is not None:  # a preset's values unless the flags are given
        a_max = a_max if given("a_max") else preset_limits[0]
        jerk_max = jerk_max if given("jerk_max") else preset_limits[1]
    route = None
    if map_path is not None:
        if given("road_text"):
            raise click.UsageError("give --road or --map, not both")
        route, v_max = _route(map_path, lanelets, shape, v_max)
    elif lanelets is not None:
        raise click.BadParameter("needs --map", param_hint="--lanelets")
    try:
        vehicle = take_vehicle(vehicle_kw)
        limits = PlanLimits(v_max, v_min, a_max, jerk_max, peak_accel, min_load, allow_stops)
        grid = PlanGrid(ds, dv)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    if not (math.isfinite(time_weight) and time_weight > 0):
        raise click.BadParameter(f"must be > 0, got {time_weight}", param_hint="--time-weight")
    if time_budget is not None and not (math.isfinite(time_budget) and time_budget > 0):
        raise click.BadParameter(f"must be > 0 s, got {time_budget}", param_hint="--time-budget")
    if v_start is not None and not (v_min <= v_start <= v_max):
        raise click.BadParameter(f"must lie within --v-min..--v-max ({v_min:g}..{v_max:g} km/h)"
                                 f", got {v_start:g}", param_hint="--v-start")  # fmt: skip
    if route is None:
        _, road = _road(road_text, envelope)
    else:
        road = route.road
        if envelope != "point":
            from ridechaos.road._envelope import envelope as tyre_envelope

            road = tyre_envelope(road, envelope)
    if evaluate is not None:
        return _evaluate(evaluate, road, vehicle, limits, time_weight, as_json)
    if not no_files:
        check_writable(out)
    try:
        res = plan_speed(road, vehicle, limits, grid, time_weight, v_start,
                         time_budget=time_budget, refine=not no_refine,
                         refine_sweeps=refine_sweeps)  # fmt: skip
    except NoAdmissiblePlan as exc:
        raise click.UsageError(str(exc)) from None
    summary = _summary(res, road)
    summary["v_start_kmh"] = v_start
    summary["limits_preset"] = limits_preset
    if route is not None:
        summary["route"] = {"map": str(map_path), "lanelets": list(route.lanelets),
                            "length_m": route.length_m, "v_max_kmh": v_max,
                            "bumps": [dict(b) for b in route.bumps]}  # fmt: skip
    if not no_compare:
        from ridechaos.plan._compare import best_constant, compare

        best = best_constant(road, vehicle, limits, grid, time_weight)
        summary["comparison"] = compare(road, vehicle, res, limits, best, v_start=v_start,
                                        time_weight=time_weight)  # fmt: skip
    summary["configuration"] = {"vehicle": vehicle.to_dict(), "road": road.to_dict(),
                                "envelope": envelope}  # fmt: skip
    if not no_files:
        from ridechaos.plot import save_figure
        from ridechaos.plot._roads import plot_plan
        from ridechaos.units import ms_to_kmh

        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        # every sample of the driven table, floats as repr writes them (they read back exactly)
        with atomic_path(folder / "plan.csv") as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["s_m", "v_kmh", "t_s", "a_x"])
            for row in zip(res["s"], ms_to_kmh(res["v"]), res["t"], res["a_x"], strict=True):
                w.writerow([repr(float(x)) for x in row])
        with atomic_path(folder / "speed_table.csv") as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t_s", "v_kmh"])
            for tt, vv in zip(res["t"], ms_to_kmh(res["v"]), strict=True):
                w.writerow([repr(float(tt)), repr(float(vv))])
        files = [folder / "plan.csv", folder / "speed_table.csv"]
        if route is not None:
            from ridechaos.maps import trajectory, write_trajectory_csv

            files.append(write_trajectory_csv(folder / "trajectory.csv", trajectory(
                route, res["t"], res["v"], s=res["s"], a=res["a_x"])))  # fmt: skip
        files += save_figure(plot_plan(res, road), folder / "plan")
        summary["files"] = [str(f) for f in files] + [str(folder / "plan.json")]
        write_text(folder / "plan.json", json.dumps(_clean(summary), indent=1))
    if as_json:
        click.echo(json.dumps(_clean(summary)))
    else:
        fin = summary["final"]
        ref = summary.get("refinement") or {}
        if ref.get("accepted"):
            click.echo(f"refined on the real pass: J {ref['grid_plan']['cost_J']:.4f} -> "
                       f"{ref['refined']['cost_J']:.4f} ({ref['evaluations']} passes)")
        click.echo(f"plan over {road.name}: J {fin.get('cost_J', float('nan')):.4f}, "
                   f"{fin.get('time_s', float('nan')):.2f} s, "
                   f"{summary['grid']['stretches']} stretches x {summary['grid']['speeds']} "
                   f"speeds, {summary['repairs']} repair(s); constraints hold: "
                   f"{fin.get('all_constraints_hold')}")  # fmt: skip
        for r in summary.get("comparison", []):
            if r["status"] == "ok":
                click.echo(f"  {r['strategy']:48s} {r['time_s']:7.2f} s  a_w {r['a_w']:.3f}  "
                           f"VDV {r['vdv']:.3f}  peak {r['peak_g']:.3f} g  min load "
                           f"{r['min_load_ratio']:.2f}  {'ok' if r['constraints_hold'] else 'breaks ' + ', '.join(r['broken'])}")  # noqa: E501
            else:
                click.echo(f"  {r['strategy']:48s} {r['status']}: {r.get('reason', '')}")
        for f in summary.get("files", []):
            click.echo(f"wrote {f}")
    return 0


def _summary(res, road) -> dict:
    from ridechaos.units import ms_to_kmh

    fin = {k: v for k, v in res["final"].items()}
    active = res["active"]
    runs, start = [], 0
    for k in range(1, len(active) + 1):
        if k == len(active) or active[k] != active[start]:
            runs.append({"from_m": float(res["boundaries_m"][start]),
                         "to_m": float(res["boundaries_m"][k]), "active": active[start]})
            start = k
    return {
        "road": road.name, "final": fin, "grid_time_s": res["grid_time_s"],
        "grid_cost": res["grid_cost"], "repairs": res["repairs"],
        "refinement": res.get("refinement"), "grid_note": res.get("grid_note"),
        "grid": {"ds_m": res["grid"]["ds"], "dv_kmh": res["grid"]["dv_kmh"],
                 "stretches": len(active), "speeds": int(len(res["speeds_kmh"]))},
        "limits": res["limits"], "time_weight": res["time_weight"],
        "time_budget_s": res["time_budget_s"],
        "time_budget_met": (None if res["time_budget_s"] is None else
                            bool(fin.get("time_s", math.inf) <= res["time_budget_s"])),
        "speed_kmh_min": float(ms_to_kmh(res["v"].min())),
        "speed_kmh_max": float(ms_to_kmh(res["v"].max())),
        "active_constraints": runs,
    }  # fmt: skip


def read_speed_table(path: str):
    """``(t, v)`` (s, m/s) from a CSV with ``t_s`` and ``v_kmh`` columns (a header naming
    them, in any order, as ``speed_table.csv`` and ``plan.csv`` have), or headerless ``t, v``
    rows; ``ValueError`` with a one-line reason for anything else."""
    import numpy as np

    from ridechaos.units import kmh_to_ms

    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].strip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: empty; expected 't_s,v_kmh' rows")
    head = [c.strip() for c in rows[0]]
    cols, first = (0, 1), 1
    try:
        float(head[0])
    except ValueError:
        first = 2
        if "t_s" not in head or "v_kmh" not in head:
            raise ValueError(f"{path}: the header {','.join(head)!r} has no t_s and v_kmh "
                             "columns") from None  # fmt: skip
        cols = (head.index("t_s"), head.index("v_kmh"))
        rows = rows[1:]
    t, v = [], []
    for n, r in enumerate(rows, start=first):
        try:
            t.append(float(r[cols[0]]))
            v.append(float(r[cols[1]]))
        except (ValueError, IndexError):
            raise ValueError(f"{path}: bad row {n}: {','.join(r)!r}") from None
    t, v = np.array(t), np.array(v)
    if t.size < 2:
        raise ValueError(f"{path}: a speed table needs at least 2 rows, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise ValueError(f"{path}: the table holds a value that is not finite")
    if t[0] != 0.0 or np.any(np.diff(t) <= 0):
        raise ValueError(f"{path}: the times must start at 0 and strictly increase")
    if np.any(v <= 0):
        raise ValueError(f"{path}: the speeds must all be > 0 km/h")
    return t, kmh_to_ms(v)


def _evaluate(path, road, vehicle, limits, time_weight, as_json) -> int:
    """``plan --evaluate``: the judge of any profile, the planner's final check."""
    from ridechaos.plan import drive

    try:
        t, v = read_speed_table(path)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    fin, _ = drive(road, vehicle, t, v, limits, time_weight)
    fin["table"] = str(path)
    fin["road"] = road.name
    fin["limits"] = {k: getattr(limits, k) for k in limits.__dataclass_fields__}
    if as_json:
        click.echo(json.dumps(_clean(fin)))
        return 0
    if fin["status"] != "ok":
        click.echo(f"{path} over {road.name}: the pass {fin['status']}: {fin.get('reason', '')}")
        return 0
    click.echo(f"{path} over {road.name}: J {fin['cost_J']!r} = {time_weight:g} x T "
               f"{fin['time_s']!r} s + D {fin['discomfort_D']!r} m^2/s^3 "
               f"({fin['rk4_steps']} RK4 steps)")  # fmt: skip
    click.echo(f"  a_w {fin['a_w_seat']:.4f} m/s^2, VDV {fin['vdv_seat']:.4f} m/s^1.75, peak "
               f"{fin['peak_body_acceleration_g']:.4f} g, min load ratio front "
               f"{fin['min_load_ratio_front']:.4f} rear {fin['min_load_ratio_rear']:.4f}")
    for name, c in fin["constraints"].items():
        rel = "<=" if name not in ("tyre_load", "road_covered") else (
            ">" if name == "tyre_load" else ">=")  # fmt: skip
        click.echo(f"  {name:18s} {'pass' if c['ok'] else 'FAIL'}  {c['value']:.6g} "
                   f"(must be {rel} {c['limit']:.6g})")  # fmt: skip
    click.echo(f"all constraints hold: {fin['all_constraints_hold']}")
    return 0


def _route(map_path, lanelets, shape, v_max):
    """The route through a map (one-line errors for a bad map or route) and the speed cap: the
    lowest speed limit of its lanelets where that is below ``v_max`` (the planner takes one
    limit for the whole road)."""
    from ridechaos.maps import MapError, read_lanelet_map, route
    from ridechaos.road._shapes import SHAPES

    if shape not in SHAPES:
        raise click.BadParameter(f"unknown hump shape {shape!r}; allowed: {', '.join(SHAPES)}",
                                 param_hint="--shape")  # fmt: skip
    ids = None if lanelets is None else [x.strip() for x in lanelets.split(",") if x.strip()]
    try:
        the_map = read_lanelet_map(map_path)
        r = route(the_map, ids, shape=shape)
    except MapError as exc:
        raise click.BadParameter(str(exc), param_hint="--map") from None
    except OSError as exc:
        raise click.BadParameter(f"cannot read {map_path}: {exc.strerror}", param_hint="--map") from None
    limits = [x for x in r.speed_limit_kmh if x is not None]
    return r, min([v_max, *limits])
