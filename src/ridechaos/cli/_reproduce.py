"""``ridechaos reproduce``: the paper's three cases, end to end, as one report."""

from __future__ import annotations

import time
from pathlib import Path

import click

from ridechaos.io._files import check_writable

from ._common import Progress
from ._options import with_model


@click.command()
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/reproduce",
              show_default=True, help="output folder for the report, figures, data and tables")
@click.option("--quick", is_flag=True,
              help="coarser speed grids (0.5 km/h; quasi-static 2.5 km/h): about a minute")
@click.option("--quiet", is_flag=True, help="no progress bars")
@with_model
def reproduce(vehicle, road, numerics, out, quick, quiet):
    """Run the paper's study (constant speed, deceleration, acceleration) and write a report
    with the verdict on each of its claims: DIR/report.html, DIR/report.md, DIR/manifest.json,
    figures (PNG, SVG), datasets (NetCDF) and tables (CSV, JSON)."""
    from ridechaos.reproduce import StudySettings, run_study, write_report

    folder = check_writable(Path(out))
    settings = StudySettings.make(quick)

    def progress(label, total):
        return Progress(label, total, enabled=not quiet)

    t0 = time.perf_counter()
    res = run_study(folder, settings, vehicle, road, numerics, progress=progress)
    command = "ridechaos reproduce" + (" --quick" if quick else "")
    paths = write_report(folder, res, command)
    for line in _headline(res):
        click.echo(line)
    click.echo(f"wrote {paths[1]} ({len(res['files']) + 3} files, "
               f"{time.perf_counter() - t0:.0f} s)")  # fmt: skip
    return 0


def _headline(res):
    for name, case in res["cases"].items():
        regs = "; ".join(f"{r['class']} {min(r['from_kmh'], r['to_kmh']):.2f}-"
                         f"{max(r['from_kmh'], r['to_kmh']):.2f}" for r in case["regions"])
        yield f"{name:10s} {regs}"
        for c in case["claims"]:
            yield f"           paper: {c['claim']:38s} -> {c['verdict']}"
    orb = res.get("orbits")
    if orb:
        bifs = ", ".join(f"{b['kind']} at {b['speed_kmh']:.3f} km/h" for b in orb["bifurcations"]
                         if b["kind"] != "grazing") or "none"  # fmt: skip
        yield (f"orbits     {orb['stable']} of {orb['speeds']} speeds certified stable period-1 "
               f"(largest |mu| {orb['max_modulus']:.4f}); bifurcations on the 30-100 km/h "
               f"branch: {bifs}")  # fmt: skip
