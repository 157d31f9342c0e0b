"""``ridechaos analyze``: everything about one speed, with the evidence for its class."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ridechaos.io._files import check_writable
from ridechaos.model._layout import DISPLACEMENT_NAMES as FOUR

from ._options import Required, with_model


@click.command()
@click.option("--speed", type=float, cls=Required, help="constant speed [km/h]")
@click.option("--variable", "variables", type=click.Choice(FOUR), multiple=True,
              help="variable(s) for the four-panel figure  [default: all four]")
@click.option("--figure-label", default=None, help="label for the figures' titles (e.g. 'Fig. 9')")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/analyze",
              show_default=True, help="output folder")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object to stdout")
@with_model
def analyze(vehicle, road, numerics, speed, variables, figure_label, out, no_files, as_json):
    """Analyse one constant speed: class and its evidence, Lyapunov spectrum, 0-1 test, and the
    four-panel figures (phase portrait, Poincaré map, time history, power spectrum)."""
    if not speed > 0:
        raise click.BadParameter(f"must be a speed > 0 km/h, got {speed}", param_hint="--speed")
    from ridechaos.reproduce._speed import analyze_speed, write_four_panels

    if not no_files:
        check_writable(out)
    result = analyze_speed(vehicle, road, numerics, speed)
    if not no_files:
        result["files"] = [str(p) for p in write_four_panels(
            vehicle, road, numerics, speed, variables or FOUR, Path(out), figure_label)]  # fmt: skip
    if as_json:
        click.echo(json.dumps(result))
    else:
        click.echo(f"{speed:g} km/h: {result['class']} ({result['reason']})")
        click.echo(f"  LLE {result['lle']:.4g} ± {result['lle_uncertainty']:.2g} 1/s over "
                   f"{result['lle_periods']} periods, section drift {result['section_drift']:.2e}, "
                   f"0-1 test K = {result['zero_one_K']}")  # fmt: skip
        ext, short = result.get("lle_extended"), result["lle_short"]
        if ext:
            click.echo(f"  record extended to {ext['periods']} periods ({ext['stopped_by']}); the "
                       f"{short['periods']}-period record gave LLE {short['lle']:.4g} ± "
                       f"{short['uncertainty']:.2g} 1/s: {short['class']} ({short['reason']})")
        click.echo("  spectrum [1/s]: " + ", ".join(f"{x:.3g}" for x in result["spectrum"]))
        for f in result.get("files", []):
            click.echo(f"wrote {f}")
    return 0
