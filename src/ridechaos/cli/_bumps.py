"""``ridechaos bumps``: a crossing speed for every speed bump of a Lanelet2 map, and the speeds
in the autonomous-driving stacks' own forms."""

from __future__ import annotations

import json
import math
from pathlib import Path

import click

from ridechaos.io._files import check_writable, write_text

from ._common import clean_json
from ._options import take_vehicle, vehicle_options, with_config

# the hump shape of a bump whose way has no `shape` tag: the road library's default, the
# round-top (circular-arc) hump of the UK's and most cities' designs
DEFAULT_SHAPE = "circular"


def _shapes():
    from ridechaos.road._shapes import SHAPES

    return SHAPES


@click.command()
@click.argument("map_path", metavar="MAP.osm", type=click.Path(dir_okay=False))
@click.option("--shape", default=DEFAULT_SHAPE, show_default=True,
              help="hump shape of a bump without a `shape` tag: trapezoid, circular, cosine, "
                   "parabolic or flat-top")  # fmt: skip
@click.option("--default-height", type=float, default=None,
              help="height [m] of a bump without a `height` tag (by default such a bump is an "
                   "error; Autoware takes 0.5 m)")  # fmt: skip
@click.option("--v-max", type=float, default=50.0, show_default=True,
              help="cap on every crossing speed [km/h]; a lanelet's speed_limit lowers it")
@click.option("--peak-accel", type=float, default=0.5, show_default=True,
              help="largest vertical body acceleration [g]")
@click.option("--min-load", type=float, default=0.0, show_default=True,
              help="smallest tyre load, a fraction of the static load (0: no lift-off)")
@click.option("--max-mtvv", type=float, default=0.8, show_default=True,
              help="largest MTVV at the seat [m/s^2] (ISO 2631-1; 0.8: the lower edge of "
                   "'uncomfortable')")  # fmt: skip
@click.option("--resolution", type=float, default=0.5, show_default=True,
              help="speed resolution [km/h]")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/bumps",
              show_default=True,
              help="folder for bumps.json, bumps.csv, bumps.png, speed_bump.param.yaml, "
                   "apollo.flags and the map with slow_down_speed tags")  # fmt: skip
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@vehicle_options
@with_config
def bumps(map_path, shape, default_height, v_max, peak_accel, min_load, max_mtvv, resolution,
          out, no_files, as_json, **vehicle_kw):  # fmt: skip
    """A crossing speed for every speed bump of a Lanelet2 map (as Autoware writes them): the
    fastest constant speed at which the nonlinear car holds the peak acceleration, tyre load,
    stop and ISO 2631-1 comfort limits over the whole pass, beside Autoware's and Apollo's speeds;
    writes the map with slow_down_speed tags, Autoware's speed_bump.param.yaml fitted to the
    bumps, Apollo's flag, a CSV and a figure."""
    if shape not in _shapes():
        raise click.BadParameter(f"unknown hump shape {shape!r}; allowed: {', '.join(_shapes())}",
                                 param_hint="--shape")  # fmt: skip
    if default_height is not None and not (math.isfinite(default_height) and 0 < default_height <= 0.5):
        raise click.BadParameter(f"must be a height in (0, 0.5] m, got {default_height}",
                                 param_hint="--default-height")  # fmt: skip
    if not (math.isfinite(resolution) and 0.01 <= resolution <= 5):
        raise click.BadParameter(f"must be between 0.01 and 5 km/h, got {resolution}",
                                 param_hint="--resolution")  # fmt: skip
    try:
        vehicle = take_vehicle(vehicle_kw)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    from ridechaos.av import CrossingLimits

    try:
        limits = CrossingLimits(v_max_kmh=v_max, peak_accel_g=peak_accel, min_load_ratio=min_load,
                                max_mtvv=max_mtvv)  # fmt: skip
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    from ridechaos.maps import MapError, read_lanelet_map

    try:
        the_map = read_lanelet_map(map_path, default_height=default_height)
    except MapError as exc:
        raise click.BadParameter(str(exc), param_hint="MAP.osm") from None
    except OSError as exc:
        raise click.BadParameter(f"cannot read {map_path}: {exc.strerror}",
                                 param_hint="MAP.osm") from None  # fmt: skip
    if not the_map.bumps:
        raise click.BadParameter(f"{map_path} has no speed bump (no regulatory element of "
                                 "subtype speed_bump on a lanelet)", param_hint="MAP.osm")  # fmt: skip
    folder = Path(out)
    if not no_files:
        check_writable(out)
    result = bump_speeds(the_map, vehicle, limits, shape, resolution)
    result["vehicle"] = vehicle_kw.get("vehicle_name") or "paper"
    if not no_files:
        result["files"] = [str(f) for f in write_bump_files(result, the_map, map_path, folder)]
    if as_json:
        click.echo(json.dumps(clean_json(result)))
        return 0
    click.echo(f"{map_path}: {len(result['bumps'])} bump crossing(s) on "
               f"{len({b['lanelet'] for b in result['bumps']})} lanelet(s)")  # fmt: skip
    click.echo("  bump@lanelet         h[m]   L[m]  shape      km/h   binding            "
               "Autoware  Apollo")  # fmt: skip
    for b in result["bumps"]:
        kmh = "none" if b["speed_kmh"] is None else f"{b['speed_kmh']:g}"
        bind = b["binding"]["name"] if b["binding"] else "-"
        click.echo(f"  {b['id'] + '@' + b['lanelet']:20s} {b['height_m']:.3f}  {b['length_m']:5.2f}  "
                   f"{b['shape']:9s}  {kmh:5s}  {bind:18s} {b['autoware_kmh']:6.1f}  "
                   f"{b['apollo_kmh']:6.1f}")  # fmt: skip
    fit = result["autoware_fit"]
    if fit:
        click.echo(f"Autoware line fitted to these speeds: worst error {fit['worst_error_kmh']:.1f} km/h")
    click.echo(f"Apollo: {result['apollo_flag'] or 'no single speed (a bump has none admissible)'}")
    for f in result.get("files", []):
        click.echo(f"wrote {f}")
    return 0


def bump_speeds(the_map, vehicle, limits, shape: str, resolution: float) -> dict:
    """The crossing speeds of every bump crossing of a map (one per bump and lanelet)."""
    from dataclasses import asdict

    from ridechaos.av import BumpSpec, apollo_flag_line, crossing_speeds, fit_autoware
    from ridechaos.av._bumps import limits_dict

    specs = []
    for b in the_map.bumps:
        specs.append(BumpSpec(id=f"{b.id}@{b.lanelet}", height_m=b.height_m, length_m=b.length_m,
                              shape=b.shape or shape, speed_limit_kmh=b.speed_limit_kmh))  # fmt: skip
    results = crossing_speeds(specs, vehicle, limits, resolution_kmh=resolution)
    rows = []
    for b, r in zip(the_map.bumps, results, strict=True):
        row = {"id": b.id, "lanelet": b.lanelet, "regulatory_element": b.regulatory_element,
               "s_m": b.s_m, **{k: v for k, v in r.items() if k != "id"}}  # fmt: skip
        if b.slow_down_speed_kmh is not None:
            row["map_slow_down_speed_kmh"] = b.slow_down_speed_kmh
        rows.append(row)
    ok = [r for r in rows if r["speed_kmh"] is not None]
    fit = None
    if len(ok) >= 2:
        params, worst = fit_autoware([r["height_m"] for r in ok], [r["speed_kmh"] for r in ok])
        fit = {"speed_calculation": asdict(params), "worst_error_kmh": worst}
    try:
        apollo = apollo_flag_line(results)
    except ValueError:
        apollo = None
    return {"map": str(the_map.path), "frame": the_map.frame, "bumps": rows,
            "limits": limits_dict(limits), "default_shape": shape, "resolution_kmh": resolution,
            "autoware_fit": fit, "apollo_flag": apollo}  # fmt: skip


def write_bump_files(result: dict, the_map, map_path: str, folder: Path) -> list[Path]:
    """bumps.json, bumps.csv, bumps.png, speed_bump.param.yaml (fitted), apollo.flags and the
    map with a slow_down_speed on every bump that has an admissible speed."""
    from ridechaos.av import AutowareParams, plot_crossing_speeds, write_bumps_csv
    from ridechaos.av import write_speed_bump_param_yaml as write_yaml
    from ridechaos.maps import write_with_speeds
    from ridechaos.plot import save_figure

    folder.mkdir(parents=True, exist_ok=True)
    files = [write_bumps_csv(folder / "bumps.csv", result["bumps"])]
    fit = result["autoware_fit"]
    params = AutowareParams(**fit["speed_calculation"]) if fit else AutowareParams()
    files.append(write_yaml(folder / "speed_bump.param.yaml", params))
    if result["apollo_flag"]:
        files.append(write_text(folder / "apollo.flags", result["apollo_flag"] + "\n"))
    speeds: dict[str, float] = {}
    for b in result["bumps"]:  # a bump across several lanelets: the slowest of its crossings
        if b["speed_kmh"] is not None:
            speeds[b["id"]] = min(speeds.get(b["id"], math.inf), b["speed_kmh"])
    dst = folder / (Path(map_path).stem + ".speeds.osm")
    write_with_speeds(map_path, dst, speeds)
    files.append(dst)
    files += save_figure(plot_crossing_speeds(result["bumps"], title=Path(map_path).name),
                         folder / "bumps")  # fmt: skip
    files.append(write_text(folder / "bumps.json", json.dumps(clean_json(result), indent=1)))
    return [Path(f) for f in files]
