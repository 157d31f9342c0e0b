"""``ridechaos sweep``: classified bifurcation sweeps and variable-speed passes."""

from __future__ import annotations

import shutil
from pathlib import Path

import click

from ridechaos.analysis._names import MODES
from ridechaos.units import kmh_to_ms

from ._common import Progress, exact_kmh, kmh_grid, write_regions
from ._options import with_model


def run_sweep(vehicle, road, numerics, speeds_kmh, mode, progress=True, label="sweep",
              store=None, chunk=512, resume=False, client=None):  # fmt: skip
    """A classified constant-speed sweep with a progress bar (mode independent/up/down);
    chunked into ``store`` (resumable, optionally on a Dask ``client``) when a store is given."""
    import numpy as np

    from ridechaos.analysis import constant_sweep
    from ridechaos.distributed import chunked_sweep

    bar = Progress(f"{label} ({mode}, transient {numerics.transient:g} s)", len(speeds_kmh),
                   progress)  # fmt: skip
    try:
        v = kmh_to_ms(np.asarray(speeds_kmh))
        if store is None:
            ds = constant_sweep(v, vehicle, road, numerics, mode=mode, progress=bar)
        else:
            ds = chunked_sweep(v, vehicle, road, numerics, mode, store=store, chunk=chunk,
                               resume=resume, client=client, progress=bar)  # fmt: skip
        return exact_kmh(ds, speeds_kmh)
    finally:
        bar.close()


def region_rows(ds, transient):
    from ridechaos.analysis import merge_classes, regions

    rows = regions(ds["speed_kmh"].values, merge_classes(ds["motion_class"].values))
    return [{"transient_s": transient, **r} for r in rows]


@click.command()
@click.option("--from", "v_from", type=float, default=30.0, show_default=True,
              help="lowest speed [km/h]")
@click.option("--to", "v_to", type=float, default=100.0, show_default=True,
              help="highest speed [km/h]")
@click.option("--step", type=float, default=0.01, show_default=True, help="speed step [km/h]")
@click.option("--mode", type=click.Choice(MODES), default="independent", show_default=True,
              help="independent: every speed from rest; up/down: quasi-static continuation; "
                   "accelerate/decelerate: the paper's variable-speed pass")
@click.option("--compare-transient", type=float, default=None,
              help="also sweep with this (short) transient [s] and show both side by side")
@click.option("--k", "k", type=float, default=1.0, show_default=True,
              help="time stretch of the paper's passes (>= 1)")
@click.option("--lead-in", type=float, default=0.0, show_default=True,
              help="seconds at the entry speed before a pass")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/sweep",
              show_default=True, help="output folder")
@click.option("--chunk", type=click.IntRange(min=1), default=512, show_default=True,
              help="speeds per chunk; each finished chunk is saved at once in DIR/chunks")
@click.option("--resume", is_flag=True,
              help="finish an interrupted sweep in DIR (same configuration required)")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="start a local Dask cluster with this many worker processes")
@click.option("--scheduler", default=None,
              help="address of a running Dask scheduler (e.g. tcp://host:8786) to send chunks to")
@click.option("--section-dtype", type=click.Choice(["float64", "float32"]), default="float64",
              show_default=True,
              help="precision of the sections stored in sweep.nc (float32: a third of the size; "
                   "the classes and exponents are computed in float64 either way)")
@click.option("--quiet", is_flag=True, help="no progress bar")
@with_model
def sweep(vehicle, road, numerics, v_from, v_to, step, mode, compare_transient, k, lead_in, out,
          chunk, resume, workers, scheduler, section_dtype, quiet):  # fmt: skip
    """Bifurcation sweep over a speed grid: sections, Lyapunov exponents, classes and regions.

    Writes DIR/sweep.nc, DIR/bifurcation.{png,svg} and DIR/regions.{csv,json}.
    """
    from ridechaos.analysis import pass_sweep
    from ridechaos.distributed import make_client
    from ridechaos.integrate import check_sweep_work
    from ridechaos.io import check_writable, save_dataset
    from ridechaos.plot import plot_bifurcation, save_figure

    if mode not in ("accelerate", "decelerate"):
        # the grid and its work are checked before anything is written
        speeds = kmh_grid(v_from, v_to, step, numerics)
        check_sweep_work(kmh_to_ms(speeds), road, numerics)
    folder = check_writable(Path(out))
    written = []
    if mode in ("accelerate", "decelerate"):
        lo, hi = (v_from, v_to)
        kw = {"v_from_kmh": lo, "v_to_kmh": hi} if mode == "accelerate" else {
            "v_from_kmh": hi, "v_to_kmh": lo}  # fmt: skip
        ds = pass_sweep(mode, vehicle, road, numerics, k=k, lead_in=lead_in, **kw)
        written.append(save_dataset(ds, folder / "sweep.nc", section_dtype=section_dtype))
        title = f"{mode} pass {kw['v_from_kmh']:g} -> {kw['v_to_kmh']:g} km/h, k = {k:g}"
        written += save_figure(plot_bifurcation(ds, title=title), folder / "bifurcation",
                               formats=("png", "svg"))  # fmt: skip
        note = [{"transient_s": None, "class": "not defined for a pass (it never settles on an "
                 "attractor); use --mode up/down for the quasi-static reading", "from_kmh": None,
                 "to_kmh": None, "n_speeds": int(ds.sizes["sample"]), "boundary_kmh": None}]
        written += write_regions(note, folder)
    else:
        client = make_client(scheduler, workers)
        try:
            ds = run_sweep(vehicle, road, numerics, speeds, mode, not quiet,
                           store=folder / "chunks", chunk=chunk, resume=resume, client=client)
        finally:
            if client is not None:
                client.close()
        written.append(save_dataset(ds, folder / "sweep.nc", section_dtype=section_dtype))
        shutil.rmtree(folder / "chunks", ignore_errors=True)  # merged and saved: not needed again
        rows = region_rows(ds, numerics.transient)
        title = f"constant speed ({mode}), transient {numerics.transient:g} s"
        written += save_figure(plot_bifurcation(ds, title=title), folder / "bifurcation",
                               formats=("png", "svg"))  # fmt: skip
        if compare_transient is not None:
            short = numerics.replace(transient=compare_transient)
            ds2 = run_sweep(vehicle, road, short, speeds, mode, not quiet, label="comparison")
            written.append(save_dataset(ds2, folder / "sweep_short_transient.nc",
                                        section_dtype=section_dtype))  # fmt: skip
            rows += region_rows(ds2, compare_transient)
            title2 = f"constant speed ({mode}), transient {compare_transient:g} s"
            written += save_figure(plot_bifurcation(ds2, title=title2),
                                   folder / "bifurcation_short_transient",
                                   formats=("png", "svg"))  # fmt: skip
        written += write_regions(rows, folder)
        for r in rows:
            click.echo(f"transient {r['transient_s']:>5g} s  {r['class']:15s} "
                       f"{r['from_kmh']:7.2f} - {r['to_kmh']:7.2f} km/h  ({r['n_speeds']} speeds)")
    for p in written:
        click.echo(f"wrote {p}")
    return 0
