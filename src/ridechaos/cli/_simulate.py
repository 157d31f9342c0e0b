"""``ridechaos simulate``: one speed or one speed profile."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import click

from ridechaos.io._files import check_writable
from ridechaos.model import STATE_NAMES
from ridechaos.units import kmh_to_ms

from ._options import with_model

PROFILES = ("constant", "accelerate", "decelerate", "ramp", "table")


def _read_table(path: str):
    """A CSV of ``t,v`` rows: time in s and speed in km/h (a header line is allowed)."""
    import numpy as np

    from ridechaos.speed import SpeedTable

    rows = []
    with open(path, newline="") as fh:
        for row in csv.reader(fh):
            if not row or row[0].strip().startswith("#"):
                continue
            try:
                rows.append((float(row[0]), float(row[1])))
            except (ValueError, IndexError):
                if rows:
                    raise ValueError(f"{path}: bad row {row!r}; expected 't_s,v_kmh'") from None
    if not rows:
        raise ValueError(f"{path}: no 't_s,v_kmh' rows found")
    t, v = zip(*rows, strict=True)
    return SpeedTable(t=tuple(t), v=tuple(kmh_to_ms(np.array(v)).tolist()))


def _profile(kind, k, lead_in, ramp_from, ramp_to, ramp_duration, table):
    from ridechaos.speed import LinearRamp, PaperPass

    if kind in ("accelerate", "decelerate"):
        return PaperPass(direction=kind, k=k, lead_in=lead_in)
    if kind == "ramp":
        if ramp_from is None or ramp_to is None or ramp_duration is None:
            raise click.UsageError("--profile ramp needs --ramp-from, --ramp-to and --ramp-duration")
        return LinearRamp(kmh_to_ms(ramp_from), kmh_to_ms(ramp_to), ramp_duration, lead_in)
    if table is None:
        raise click.UsageError("--profile table needs --table FILE (rows 't_s,v_kmh')")
    return _read_table(table)


@click.command()
@click.option("--speed", type=float, default=None,
              help="constant speed [km/h] (required with --profile constant)")
@click.option("--profile", type=click.Choice(PROFILES), default="constant", show_default=True,
              help="speed profile: constant, the paper's accelerate 30->100 / decelerate "
                   "100->30 km/h passes, a linear ramp, or a table")
@click.option("--k", "k", type=float, default=1.0, show_default=True,
              help="time stretch of the paper's passes (>= 1)")
@click.option("--lead-in", type=float, default=0.0, show_default=True,
              help="seconds at the entry speed before a pass")
@click.option("--ramp-from", type=float, default=None, help="ramp start speed [km/h]")
@click.option("--ramp-to", type=float, default=None, help="ramp end speed [km/h]")
@click.option("--ramp-duration", type=float, default=None, help="ramp duration [s]")
@click.option("--table", type=click.Path(exists=True, dir_okay=False), default=None,
              help="CSV of 't_s,v_kmh' rows for --profile table")
@click.option("--decimate", type=int, default=None,
              help="keep every n-th step in the time history  [default: 1/32 period]")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/simulate",
              show_default=True, help="folder for simulate.nc and time_history.png")
@click.option("--no-files", is_flag=True, help="write nothing; only print (with --json)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object to stdout")
@with_model
def simulate(vehicle, road, numerics, speed, profile, k, lead_in, ramp_from, ramp_to,
             ramp_duration, table, decimate, out, no_files, as_json):  # fmt: skip
    """Simulate one constant speed or one speed profile.

    At constant speed the section is y(nT), T = (S1 + S2)/v, for n = ceil(transient/T), ...;
    for a profile it is the state each time the front axle reaches a hump start.
    """
    import numpy as np

    from ridechaos.integrate import simulate_history, simulate_pass
    from ridechaos.io import jsonable, section_json

    if decimate is not None and decimate < 1:
        raise click.BadParameter("must be >= 1", param_hint="--decimate")
    if decimate is None:
        decimate = max(1, numerics.steps_per_period // 32)
    if not no_files:
        check_writable(out)
    result = {"profile": profile, "force_law": vehicle.force_law}
    if profile == "constant":
        if speed is None:
            raise click.UsageError("--profile constant needs --speed KMH")
        if not (math.isfinite(speed) and speed > 0):
            raise click.BadParameter(f"must be a speed > 0 km/h, got {speed}",
                                     param_hint="--speed")  # fmt: skip
        from ridechaos.integrate import configuration, run_strobe, section_times, strobe_dataset

        v = kmh_to_ms(speed)
        # the arrays first: the dataset (xarray, 0.7 s of imports) and the time history are
        # made only when they are written or needed to explain a divergence
        out_arrays = run_strobe([v], vehicle, road, numerics)
        sec = out_arrays[0][0]
        n0 = out_arrays[3]
        status = "ok" if int(out_arrays[2][0]) == 0 else "diverged"
        result.update(speed_kmh=speed, period_s=road.period / v, first_period=int(n0[0]),
                      section_time=[jsonable(t) for t in section_times([v], n0, road, numerics)[0]])
        configuration_ = configuration(vehicle, road, numerics, None, lyapunov=False)

        def section_ds():
            return strobe_dataset([v], out_arrays, vehicle, road, numerics)

        def history():
            return simulate_history(v, vehicle, road, numerics, decimate=decimate)

        title = f"{speed:g} km/h, {vehicle.force_law} law, h = {road.h * 1e3:g} mm"
    else:
        prof = _profile(profile, k, lead_in, ramp_from, ramp_to, ramp_duration, table)
        pass_ds = simulate_pass(prof, vehicle, road, numerics)
        sec = pass_ds["section"].values
        status = pass_ds.attrs["status"]
        result.update(profile_settings=prof.to_dict(),
                      section_time=[jsonable(t) for t in pass_ds["section_time"].values],
                      section_speed_kmh=[jsonable(x)
                                         for x in pass_ds["section_speed_kmh"].values])
        configuration_ = json.loads(pass_ds.attrs["configuration"])

        def section_ds():
            return pass_ds

        def history():
            return simulate_history(prof, vehicle, road, numerics, decimate=decimate)

        title = f"{profile} pass, {vehicle.force_law} law, h = {road.h * 1e3:g} mm"
    result["status"] = status
    hist = history() if (status != "ok" or not no_files) else None
    if status != "ok":
        from ridechaos.integrate._roads import explain_divergence

        result["reason"] = explain_divergence(hist["time"].values, hist["state"].values, vehicle)
    result["section"] = section_json(sec, STATE_NAMES)
    result["configuration"] = configuration_
    if not no_files:
        from ridechaos.io import save_dataset
        from ridechaos.plot import plot_history, save_figure

        folder = Path(out)
        nc = save_dataset(section_ds(), folder / "simulate.nc", groups={"history": hist})
        figs = save_figure(plot_history(hist, title=title), folder / "time_history",
                           formats=("png",))  # fmt: skip
        result["files"] = [str(nc)] + [str(p) for p in figs]
    if as_json:
        click.echo(json.dumps(result))
    else:
        click.echo(f"status: {status}; {len(sec)} section samples")
        if "reason" in result:
            click.echo(f"  {result['reason']}")
        for i, name in enumerate(STATE_NAMES):
            col = sec[..., i]
            if col.size and np.any(np.isfinite(col)):
                click.echo(f"  {name:7s} min {np.nanmin(col): .6e}  max {np.nanmax(col): .6e}")
        for f in result.get("files", []):
            click.echo(f"wrote {f}")
    return 0
