"""``ridechaos orbit`` and ``ridechaos continue``: periodic orbits, their Floquet multipliers,
and branches of them with the bifurcations located."""

from __future__ import annotations

import json
import math
from pathlib import Path

import click

from ridechaos.io._files import check_writable, write_text
from ridechaos.units import kmh_to_ms

from ._options import Required, with_model

# names a branch can be continued in (mirrors ridechaos.analysis.CONTINUATION_PARAMETERS,
# which loads the numerics; tests/test_orbits_cli.py checks the two agree)
PARAMETERS = ("speed", "hump-height", "hump-length", "gap", "ramp", "m-b", "J", "m-f", "m-r",
              "k-f1", "k-r1", "k-f2", "k-r2", "c-f1", "c-r1", "c-f2u", "c-f2d", "c-r2u",
              "c-r2d")  # fmt: skip


UNITS = {"hump-height": "m", "hump-length": "m", "gap": "m", "ramp": "m", "m-b": "kg",
         "m-f": "kg", "m-r": "kg", "J": "kg m^2", "k-f1": "N/m^n", "k-r1": "N/m^n",
         "k-f2": "N/m^n", "k-r2": "N/m^n", "c-f1": "N s/m", "c-r1": "N s/m", "c-f2u": "N s/m",
         "c-f2d": "N s/m", "c-r2u": "N s/m", "c-r2d": "N s/m"}  # fmt: skip


def _speed(value, name="--speed"):
    if value is None or not (math.isfinite(value) and value > 0):
        raise click.BadParameter(f"must be a speed > 0 km/h, got {value}", param_hint=name)
    return kmh_to_ms(value)


@click.command()
@click.option("--speed", type=float, cls=Required, help="constant speed [km/h]")
@click.option("--n", "n", type=click.IntRange(min=1), default=1, show_default=True,
              help="period of the orbit in excitation periods")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@with_model
def orbit(vehicle, road, numerics, speed, n, as_json):
    """The period-n orbit at one speed by Newton on the stroboscopic map: its section point,
    Floquet multipliers and exponents, stability, and the events of one period."""
    from ridechaos.analysis import halfcar_orbit
    from ridechaos.integrate import configuration
    from ridechaos.model import STATE_NAMES

    v = _speed(speed)
    orb = halfcar_orbit(v, vehicle, road, numerics, n)
    out = {"speed_kmh": speed, **orb.to_dict(), "events": orb.events,
           "saltations": orb.saltations, "steps_per_period": orb.steps_per_period,
           "point": dict(zip(STATE_NAMES, orb.to_dict()["point"], strict=True)),
           "configuration": configuration(vehicle, road, numerics, None, n=n)}  # fmt: skip
    if not orb.converged:
        out["note"] = ("Newton did not converge: no period-n orbit near the state after the "
                       "warm-up run (try another --n, or a longer --transient)")
    if as_json:
        click.echo(json.dumps(out))
        return 0
    state = "stable" if orb.stable else ("unstable" if orb.converged else "not found")
    click.echo(f"{speed:g} km/h: period-{n} orbit {state}; Newton {orb.iterations} iterations, "
               f"residual {orb.residual:.1e}")  # fmt: skip
    click.echo(f"  largest |mu| {orb.max_modulus:.6f}, Floquet exponent "
               f"{float(max(orb.floquet_exponents)):.4f} 1/s; Liouville residual "
               f"{orb.liouville_residual:.1e} ({orb.steps_per_period} steps per period)")  # fmt: skip
    for z in orb.multipliers:
        click.echo(f"  mu = {z.real:+.6f} {z.imag:+.6f}i   |mu| = {abs(z):.6f}")
    click.echo("  events per orbit: " + ", ".join(f"{k} {v}" for k, v in orb.events.items())
               + f"; saltations (touchdowns with a force jump) {orb.saltations}")
    return 0


@click.command(name="continue")
@click.option("--parameter", type=click.Choice(PARAMETERS), cls=Required,
              help="what to continue in (speed in km/h, the others in SI units)")
@click.option("--from", "p_from", type=float, cls=Required, help="start value")
@click.option("--to", "p_to", type=float, cls=Required, help="end value")
@click.option("--speed", type=float, default=None,
              help="constant speed [km/h] when the parameter is not the speed")
@click.option("--n", "n", type=click.IntRange(min=1), default=1, show_default=True,
              help="period of the orbit in excitation periods")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/continue",
              show_default=True, help="folder for branch.nc, bifurcations.json and branch.png")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@with_model
def continue_command(vehicle, road, numerics, parameter, p_from, p_to, speed, n, out, as_json):
    """Continue a periodic orbit in speed or in a vehicle or road parameter: stability along
    the branch, and the folds, period doublings, tori and grazings on it, located."""
    if not (math.isfinite(p_from) and math.isfinite(p_to)) or p_from == p_to:
        raise click.BadParameter(f"--from and --to must be two different numbers, got {p_from}, "
                                 f"{p_to}", param_hint="--to")  # fmt: skip
    if parameter == "speed":
        start, stop, v = _speed(p_from, "--from"), _speed(p_to, "--to"), None
        scale, label = 3.6, "speed [km/h]"
    else:
        start, stop, v = p_from, p_to, _speed(speed)
        scale, label = 1.0, f"{parameter} [{UNITS.get(parameter, 'SI')}]"
    folder = check_writable(Path(out))
    import numpy as np
    import xarray as xr

    from ridechaos.analysis import continue_halfcar
    from ridechaos.analysis._halfcar_orbits import EVENT_NAMES
    from ridechaos.integrate import configuration
    from ridechaos.io import save_dataset
    from ridechaos.model import STATE_NAMES
    from ridechaos.plot import plot_branch, save_figure

    br = continue_halfcar(parameter, start, stop, vehicle, road, numerics, speed=v, n=n)
    for b in br.bifurcations:
        b["parameter_display"] = b["parameter"] * scale
    cfg = configuration(vehicle, road, numerics, None, n=n, parameter=parameter,
                        start=p_from, stop=p_to, speed_kmh=speed)  # fmt: skip
    ds = xr.Dataset(
        {"point": (("point_index", "variable"), br.points),
         "multipliers_re": (("point_index", "mu"), br.multipliers.real),
         "multipliers_im": (("point_index", "mu"), br.multipliers.imag),
         "max_modulus": ("point_index", br.max_modulus()),
         "stable": ("point_index", br.stable),
         "residual": ("point_index", br.residual),
         "events": (("point_index", "event"), np.array(br.events, dtype=np.int64))},
        coords={"parameter": ("point_index", br.parameter), "variable": list(STATE_NAMES),
                "mu": np.arange(8), "event": list(EVENT_NAMES)},
        attrs={"title": "ridechaos branch of periodic orbits", "kind": "branch",
               "parameter_name": parameter, "parameter_label": label,
               "parameter_display_scale": scale, "reached_end": int(br.reached),
               "bifurcations_json": json.dumps(br.bifurcations),
               "configuration": json.dumps(cfg, sort_keys=True)},
    )  # fmt: skip
    files = [save_dataset(ds, folder / "branch.nc"),
             write_text(folder / "bifurcations.json", json.dumps(br.bifurcations, indent=1))]
    title = f"period-{n} branch in {parameter}" + (f" at {speed:g} km/h" if v else "")
    files += save_figure(plot_branch(ds, title=title), folder / "branch", formats=("png", "svg"))
    summary = {"parameter": parameter, "from": p_from, "to": p_to, "points": int(br.parameter.size),
               "reached_end": bool(br.reached), "stable_everywhere": bool(np.all(br.stable)),
               "max_modulus": float(br.max_modulus().max()), "bifurcations": br.bifurcations,
               "files": [str(f) for f in files]}  # fmt: skip
    if as_json:
        click.echo(json.dumps(summary))
        return 0
    click.echo(f"{br.parameter.size} orbits from {p_from:g} to {p_to:g}"
               + ("" if br.reached else " (stopped before the end: see the figure)")
               + f"; largest |mu| {summary['max_modulus']:.4f}")  # fmt: skip
    if not br.bifurcations:
        click.echo("no bifurcation on the branch")
    for b in br.bifurcations:
        crit = (f"  ({b['criticality']}, normal-form coefficient {b['coefficient']:.3g})"
                if "criticality" in b else "")  # fmt: skip
        click.echo(f"  {b['kind']:15s} at {parameter} = {b['parameter_display']:.10g}{crit}")
    for f in files:
        click.echo(f"wrote {f}")
    return 0
