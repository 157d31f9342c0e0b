"""``ridechaos advise`` and ``ridechaos map``: speed advice and chaos maps."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ridechaos.analysis._names import MAP_PARAMETERS
from ridechaos.io._files import check_writable, write_text
from ridechaos.units import kmh_to_ms

from ._common import Progress, exact_kmh, grid_count, kmh_grid
from ._common import clean_json as _clean
from ._options import with_model

if TYPE_CHECKING:  # annotations only: imported where used
    import numpy as np


@click.command()
@click.option("--from", "v_from", type=float, default=30.0, show_default=True, help="[km/h]")
@click.option("--to", "v_to", type=float, default=100.0, show_default=True, help="[km/h]")
@click.option("--step", type=float, default=1.0, show_default=True, help="[km/h]")
@click.option("--max-total", type=float, default=0.63, show_default=True,
              help="largest total vibration value a_v at the seat [m/s^2] (ISO 2631-1)")
@click.option("--max-travel", type=float, default=0.08, show_default=True,
              help="suspension travel limit either way [m]")
@click.option("--max-lift-off", type=float, default=0.0, show_default=True,
              help="largest fraction of time a tyre may be off the road")
@click.option("--seat-offset", type=float, default=0.4, show_default=True,
              help="seat ahead of the centre of mass [m] (negative: behind)")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/advise",
              show_default=True, help="folder for advice.json and advice.{png,svg}")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object for a planner")
@click.option("--quiet", is_flag=True, help="no progress bar")
@with_model
def advise(vehicle, road, numerics, v_from, v_to, step, max_total, max_travel, max_lift_off,
           seat_offset, out, no_files, as_json, quiet):  # fmt: skip
    """Speed advice over a hump field: speed windows ranked by comfort, with each speed's motion
    class, ISO 2631-1 comfort, tyre load, lift-off and suspension travel, and why a speed is
    advised against."""
    from ridechaos.analysis import constant_sweep
    from ridechaos.comfort import AdviceLimits, advise_speeds, ride_measures
    from ridechaos.integrate import check_sweep_work

    limits = AdviceLimits(max_total, max_travel, max_lift_off, seat_offset)
    speeds = kmh_grid(v_from, v_to, step, numerics)
    check_sweep_work(kmh_to_ms(speeds), road, numerics)
    if not no_files:
        check_writable(out)
    bar = Progress("classifying", len(speeds), not quiet)
    ds = exact_kmh(constant_sweep(kmh_to_ms(speeds), vehicle, road, numerics, progress=bar),
                   speeds)  # fmt: skip
    bar.close()
    bar = Progress("comfort", len(speeds), not quiet)
    measures = []
    for i, v in enumerate(speeds):
        measures.append(ride_measures(kmh_to_ms(v), vehicle, road, numerics, limits))
        bar(i + 1, len(speeds))
    bar.close()
    advice = advise_speeds(ds, measures, limits)
    result = _clean({"windows": advice["windows"], "speeds": advice["speeds"],
                     "limits": limits.__dict__,
                     "configuration": json.loads(ds.attrs["configuration"])})  # fmt: skip
    if not no_files:
        from ridechaos.plot import plot_advice, save_figure

        folder = Path(out)
        write_text(folder / "advice.json", json.dumps(result, indent=1))
        figs = save_figure(plot_advice(advice), folder / "advice", formats=("png", "svg"))
        result["files"] = [str(folder / "advice.json")] + [str(p) for p in figs]
    if as_json:
        click.echo(json.dumps(result))
    else:
        if not advice["windows"]:
            click.echo("no speed in the range meets the limits")
        for w in advice["windows"]:
            click.echo(f"#{w['rank']}: {w['from_kmh']:.1f}-{w['to_kmh']:.1f} km/h, a_v mean "
                       f"{w['a_v_mean']:.3f} m/s^2 (max {w['a_v_max']:.3f}), tyre load peak "
                       f"{100 * w['tyre_load_peak_max']:.0f}%")  # fmt: skip
        for f in result.get("files", []):
            click.echo(f"wrote {f}")
    return 0


def _values(text: str) -> np.ndarray:
    import numpy as np

    try:
        if ":" in text:
            lo, hi, st = (float(x) for x in text.split(":"))
            if not (st > 0 and hi >= lo and math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError
            return lo + st * np.arange(grid_count(lo, hi, st, "--values"))
        return np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise click.BadParameter(f"expected LO:HI:STEP or a comma list of numbers, got {text!r}",
                                 param_hint="--values") from None


@click.command(name="map")
@click.option("--parameter", type=click.Choice(sorted(MAP_PARAMETERS)), default="hump-height",
              show_default=True, help="the second axis")
@click.option("--values", "values_text", default="0.005:0.08:0.005", show_default=True,
              help="its values, LO:HI:STEP or a comma list (SI units)")
@click.option("--from", "v_from", type=float, default=30.0, show_default=True, help="[km/h]")
@click.option("--to", "v_to", type=float, default=100.0, show_default=True, help="[km/h]")
@click.option("--step", type=float, default=1.0, show_default=True, help="[km/h]")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/map",
              show_default=True, help="folder for map.nc and map.{png,svg}")
@click.option("--boundary-step", type=float, default=None,
              help="also continue the period-1 orbit in the parameter every this many km/h and "
                   "draw where it loses stability (and where a tyre first leaves the road)")
@click.option("--boundary-curves", is_flag=True,
              help="with --boundary-step: also trace the boundary as curves by two-parameter "
                   "continuation (through any turn in speed)")
@click.option("--quiet", is_flag=True, help="no progress bar")
@with_model
def chaos_map_command(vehicle, road, numerics, parameter, values_text, v_from, v_to, step, out,
                      boundary_step, boundary_curves, quiet):  # fmt: skip
    """Chaos map: the largest Lyapunov exponent and the motion class over speed x a parameter."""
    from ridechaos.analysis import chaos_map
    from ridechaos.io import save_dataset
    from ridechaos.plot import plot_chaos_map, save_figure

    values = _values(values_text)
    speeds = kmh_grid(v_from, v_to, step, numerics)
    if boundary_curves and boundary_step is None:
        raise click.UsageError("--boundary-curves needs --boundary-step (the curves start from "
                               "the per-speed boundary)")  # fmt: skip
    b_speeds = None if boundary_step is None else kmh_grid(v_from, v_to, boundary_step,
                                                             hint="--boundary-step")
    from ridechaos.integrate import check_sweep_work

    for _ in values:  # one sweep per value; the road's period may change with it
        check_sweep_work(kmh_to_ms(speeds), road, numerics, what=f"this map of {len(values)} x "
                         f"{len(speeds)} points")  # fmt: skip
    check_writable(out)
    bar = Progress(f"map over {parameter}", len(values), not quiet)
    ds = chaos_map(kmh_to_ms(speeds), parameter, values, vehicle, road, numerics, progress=bar)
    if "speed_kmh" in ds.coords:
        ds = exact_kmh(ds, speeds)
    if boundary_step is not None:
        from ridechaos.analysis import stability_boundary

        bar = Progress("stability boundary (continuation)", len(b_speeds), not quiet)
        bnd = stability_boundary(kmh_to_ms(b_speeds), parameter, float(values.min()),
                                 float(values.max()), vehicle, road, numerics, progress=bar)  # fmt: skip
        bar.close()
        ds = ds.merge(bnd.assign_coords(boundary_speed_kmh=("boundary_speed", b_speeds)))
        if boundary_curves:
            from ridechaos.analysis import boundary_curves as trace

            bar = Progress("boundary curves (two-parameter continuation)", 1, not quiet)
            ds = ds.merge(trace(bnd, float(values.min()), float(values.max()), vehicle, road,
                                numerics))  # fmt: skip
            bar(1, 1)
            bar.close()
    bar.close()
    folder = Path(out)
    paths = [save_dataset(ds, folder / "map.nc")]
    paths += save_figure(plot_chaos_map(ds), folder / "map", formats=("png", "svg"))
    counts = {}
    for c in ds["motion_class"].values.ravel():
        key = "periodic" if str(c).startswith("period-") else str(c)
        counts[key] = counts.get(key, 0) + 1
    click.echo("classes on the grid: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    for p in paths:
        click.echo(f"wrote {p}")
    return 0
