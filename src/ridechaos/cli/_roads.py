"""``ridechaos road`` (write a road profile) and ``ridechaos ride`` (passes over a road)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import click

from ridechaos.io._files import atomic_path, check_writable, write_text

from ._common import Progress, kmh_grid
from ._common import clean_json as _clean
from ._options import take_vehicle, vehicle_options, with_config

ROAD_HELP = ("a preset (paper, uk-round-top, watts, uk-sinusoidal, flat-top-table, speed-cushion,"
             " rumble-strip), optionally with settings (uk-round-top:count=5,spacing=60); "
             "humps:shape=cosine,height=0.05,length=3,count=3,spacing=40; iso8608:C[,length=500,"
             "seed=1]; or a CSV file of s_m,z_m rows")  # fmt: skip
ENVELOPE_CHOICES = ("point", "average", "disc", "tandem")


def _road(text: str, envelope: str, hint: str = "--road"):
    from ridechaos.road import envelope as apply_envelope
    from ridechaos.road import parse_road

    try:
        road = parse_road(text)
    except (ValueError, OSError) as exc:
        raise click.BadParameter(str(exc), param_hint=hint) from None
    return road, apply_envelope(road, envelope)


def _write_profile(path: Path, road) -> Path:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["s_m", "z_m"])
        for s, z in zip(road.s, road.z, strict=True):
            w.writerow([repr(float(s)), repr(float(z))])
    return path


def _rms(road) -> float:
    """The r.m.s. height over distance (exact for the piecewise-linear profile; knots cluster
    on curved humps, so a mean over knots would overweight them)."""
    import numpy as np

    z0, z1, h = road.z[:-1], road.z[1:], np.diff(road.s)
    return float(np.sqrt(np.sum(h * (z0 * z0 + z0 * z1 + z1 * z1) / 3) / road.length))


def _summary(road, g: float = 9.81) -> dict:
    import numpy as np

    _, kappa = road.curvature()
    convex = float(np.max(-kappa)) if kappa.size else 0.0
    return {
        "name": road.name, "recipe": road.recipe, "from_m": float(road.s[0]), "to_m": road.end,
        "knots": int(road.s.size), "max_height_m": float(np.max(road.z)),
        "min_height_m": float(np.min(road.z)), "rms_m": _rms(road),
        "max_convex_curvature_1_per_m": convex,
        "point_follower_lift_off_kmh": (3.6 * math.sqrt(g / convex)) if convex > 0 else None,
    }  # fmt: skip


@click.command()
@click.argument("road_text", metavar="ROAD")
@click.option("--envelope", type=click.Choice(ENVELOPE_CHOICES), default="point",
              show_default=True, help="tyre enveloping: the road itself, a moving average over "
              "the contact length, a rigid disc, or the two-point (tandem cam) follower")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/road",
              show_default=True, help="folder for road.csv, road.json and road.png")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def road(road_text, envelope, out, no_files, as_json):
    """Write a road profile (CSV s_m,z_m, a summary and a figure) from a preset, a hump
    sequence, an ISO 8608 class or a measured CSV, optionally through a tyre's envelope.

    ROAD is a preset (paper, uk-round-top, watts, uk-sinusoidal, flat-top-table, speed-cushion,
    rumble-strip) with optional settings after a colon (uk-round-top:count=5,spacing=60),
    humps:shape=cosine,height=0.05,length=3,count=3,spacing=40, iso8608:C[,length=500,seed=1],
    or a CSV file of s_m,z_m rows.
    """
    base, eff = _road(road_text, envelope, "ROAD")
    if not no_files:
        check_writable(out)
    result = _summary(eff)
    result["envelope"] = envelope
    if not no_files:
        from ridechaos.plot import save_figure
        from ridechaos.plot._roads import plot_road

        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        files = [_write_profile(folder / "road.csv", eff)]
        if eff is not base:
            files.append(_write_profile(folder / "road_point.csv", base))
        files += save_figure(plot_road(base, eff if eff is not base else None), folder / "road")
        result["files"] = [str(f) for f in files]
        write_text(folder / "road.json", json.dumps(result, indent=1))
        result["files"].append(str(folder / "road.json"))
    if as_json:
        click.echo(json.dumps(result))
    else:
        click.echo(f"{result['name']}: {result['knots']} knots, s = {result['from_m']:g}.."
                   f"{result['to_m']:g} m, heights {1e3 * result['min_height_m']:.1f}.."
                   f"{1e3 * result['max_height_m']:.1f} mm, r.m.s. {1e3 * result['rms_m']:.2f} mm")
        if result["point_follower_lift_off_kmh"] is not None:
            click.echo(f"a rigid point follower leaves its sharpest crest above "
                       f"{result['point_follower_lift_off_kmh']:.1f} km/h")  # fmt: skip
        for f in result.get("files", []):
            click.echo(f"wrote {f}")
    return 0


def _speeds(speeds, v_from, v_to, step):
    out = _speed_list(speeds, v_from, v_to, step)
    if max(out) > 1000:
        raise click.BadParameter(f"speeds must be at most 1000 km/h, got {max(out):g}",
                                 param_hint="--speeds" if speeds else "--to")  # fmt: skip
    return out


def _speed_list(speeds, v_from, v_to, step):
    if speeds:
        out = []
        for part in speeds.split(","):
            try:
                v = float(part)
            except ValueError:
                raise click.BadParameter(f"not a number: {part!r}", param_hint="--speeds") from None
            if not (math.isfinite(v) and v > 0):
                raise click.BadParameter(f"must be speeds > 0 km/h, got {part}",
                                         param_hint="--speeds")  # fmt: skip
            out.append(v)
        return out
    return [float(v) for v in kmh_grid(v_from, v_to, step)]


@click.command()
@click.option("--road", "road_text", default="uk-round-top", show_default=True, help=ROAD_HELP)
@click.option("--envelope", type=click.Choice(ENVELOPE_CHOICES), default="point",
              show_default=True, help="tyre enveloping model for the road")
@click.option("--speeds", default=None, help="comma-separated speeds [km/h], e.g. 20,30,40")
@click.option("--from", "v_from", type=float, default=10.0, show_default=True, help="[km/h]")
@click.option("--to", "v_to", type=float, default=60.0, show_default=True, help="[km/h]")
@click.option("--step", type=float, default=5.0, show_default=True, help="[km/h]")
@click.option("--seat-offset", type=float, default=0.4, show_default=True,
              help="seat ahead of the centre of mass [m] (negative: behind)")
@click.option("--settle", type=float, default=2.0, show_default=True,
              help="seconds driven after the rear axle leaves the road's last knot")
@click.option("--record-rate", type=float, default=500.0, show_default=True,
              help="samples per second kept of each pass [Hz]")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/ride",
              show_default=True, help="folder for ride.csv, ride.json, ride.nc and figures")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("--quiet", is_flag=True, help="no progress bar")
@vehicle_options
@with_config
def ride(road_text, envelope, speeds, v_from, v_to, step, seat_offset, settle, record_rate, out,
         no_files, as_json, quiet, **vehicle_kw):  # fmt: skip
    """Passes over a road at constant speeds: ISO 2631-1 comfort (a_w, VDV, MTVV, crest factor),
    road holding (dynamic load coefficient, smallest tyre load, time off the road), peak body
    acceleration and suspension travel, per speed, with figures."""
    try:
        vehicle = take_vehicle(vehicle_kw)
    except ValueError as exc:
        raise click.UsageError(str(exc)) from None
    for name, value, ok in (("--settle", settle, settle >= 0), ("--record-rate", record_rate,
                            record_rate >= 50), ("--seat-offset", seat_offset, True)):  # fmt: skip
        if not (math.isfinite(value) and ok):
            allowed = {"--settle": ">= 0 s", "--record-rate": ">= 50 Hz",
                       "--seat-offset": "finite"}[name]  # fmt: skip
            raise click.BadParameter(f"must be {allowed}, got {value}", param_hint=name)
    kmh = _speeds(speeds, v_from, v_to, step)
    _, road_eff = _road(road_text, envelope)
    if not no_files:
        check_writable(out)
    from ridechaos.comfort._road import ride_over_road
    from ridechaos.units import kmh_to_ms

    bar = Progress("passes", len(kmh), enabled=not (quiet or as_json))
    try:
        ds, rows = ride_over_road(road_eff, kmh_to_ms(__import__("numpy").array(kmh)), vehicle,
                                  seat_offset, settle, record_rate, progress=bar)  # fmt: skip
    finally:
        bar.close()
    for r, v in zip(rows, kmh, strict=True):
        r["speed_kmh"] = v  # the grid's own decimal value
    result = {"road": road_eff.name, "envelope": envelope, "seat_offset_m": seat_offset, "speeds": rows,
              "configuration": json.loads(ds.attrs["configuration"])}  # fmt: skip
    if not no_files:
        from ridechaos.io import save_dataset
        from ridechaos.plot import save_figure
        from ridechaos.plot._roads import plot_ride, plot_road

        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        ds = ds.assign_coords(speed_kmh=("speed", kmh, {"units": "km/h"}))
        files = [save_dataset(ds, folder / "ride.nc")]
        cols = ["speed_kmh", "status", "a_w_seat", "vdv_seat", "mtvv_seat", "crest_factor_seat",
                "use_vdv", "a_w_pitch", "a_v_total", "peak_body_acceleration_g", "dlc_front",
                "dlc_rear", "min_load_ratio_front", "min_load_ratio_rear", "lift_off_s_front",
                "lift_off_s_rear", "stop_contact_s_front", "stop_contact_s_rear",
                "travel_share_front", "travel_share_rear", "compression_max_m",
                "extension_max_m", "reason"]  # fmt: skip
        with atomic_path(folder / "ride.csv") as tmp, open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow(r)
        files.append(folder / "ride.csv")
        files += save_figure(plot_ride(rows, road_eff), folder / "ride")
        files += save_figure(plot_road(road_eff), folder / "road")
        result["files"] = [str(f) for f in files] + [str(folder / "ride.json")]
        write_text(folder / "ride.json", json.dumps(_clean(result), indent=1))
    if as_json:
        click.echo(json.dumps(_clean(result)))
    else:
        click.echo(f"{road_eff.name}, {len(rows)} speed(s)")
        click.echo("  km/h   a_w    VDV    MTVV   peak[g]  minFz/Fs(f,r)   status")
        for r in rows:
            if r["status"] == "ok":
                click.echo(f"  {r['speed_kmh']:6g} {r['a_w_seat']:.3f}  {r['vdv_seat']:.3f}  "
                           f"{r['mtvv_seat']:.3f}  {r['peak_body_acceleration_g']:.3f}    "
                           f"{r['min_load_ratio_front']:.2f}, {r['min_load_ratio_rear']:.2f}"
                           "      ok")  # fmt: skip
            else:
                click.echo(f"  {r['speed_kmh']:6g} diverged: {r.get('reason', '')}")
        for f in result.get("files", []):
            click.echo(f"wrote {f}")
    return 0
