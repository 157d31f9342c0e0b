"""``ridechaos basins``: coexisting attractors at one speed."""

from __future__ import annotations

import json
import math
from pathlib import Path

import click

from ridechaos.io._files import check_writable, write_text
from ridechaos.units import kmh_to_ms

from ._options import Required, with_model


@click.command()
@click.option("--speed", type=float, cls=Required, help="speed [km/h]")
@click.option("--samples", type=click.IntRange(1, 100_000), default=256, show_default=True,
              help="initial states (a scrambled Sobol sequence over the box)")
@click.option("--seed", type=int, default=0, show_default=True, help="seed of the sequence")
@click.option("--box-scale", type=float, default=1.0, show_default=True,
              help="scale of the box of initial states (1: +-30 mm body, +-20 mm wheels, "
                   "+-0.02 rad pitch, velocities +-0.2..0.5)")
@click.option("--out", type=click.Path(file_okay=False), default="ridechaos-out/basins",
              show_default=True, help="folder for basins.json and basins.png")
@click.option("--no-files", is_flag=True, help="write nothing; only print")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@with_model
def basins(vehicle, road, numerics, speed, samples, seed, box_scale, out, no_files, as_json):
    """Coexisting attractors at one speed: many initial states, each run to its attractor,
    polished by Newton where periodic, grouped, with each group's fraction and its 95 %
    interval."""
    from ridechaos.analysis._basins import DEFAULT_BOX
    from ridechaos.analysis._basins import basins as sample

    if not (math.isfinite(speed) and speed > 0):
        raise click.BadParameter(f"must be a speed > 0 km/h, got {speed}", param_hint="--speed")
    if not (math.isfinite(box_scale) and box_scale > 0):
        raise click.BadParameter(f"must be > 0, got {box_scale}", param_hint="--box-scale")
    if not no_files:
        check_writable(out)
    box = tuple(box_scale * b for b in DEFAULT_BOX)
    res = sample(kmh_to_ms(speed), vehicle, road, numerics, samples=samples, box=box, seed=seed)
    summary = {
        "speed_kmh": speed, "samples": res["samples"], "seed": seed, "box": list(box),
        "attractors": [{"period": a["n"], "count": a["count"], "fraction": a["fraction"],
                        "interval_95": list(a["interval"]), "stable": a["stable"],
                        "max_modulus": a["max_modulus"], "point": a["point"].tolist()}
                       for a in res["attractors"]],
        "others": {k: {"count": v["count"], "fraction": v["fraction"],
                       "interval_95": list(v["interval"])} for k, v in res["others"].items()},
        "configuration": {"vehicle": vehicle.to_dict(), "road": road.to_dict(),
                          "numerics": numerics.to_dict()},
    }  # fmt: skip
    if not no_files:
        import matplotlib.pyplot as plt

        from ridechaos.plot import save_figure

        fig, ax = plt.subplots(figsize=(6, 4.6), constrained_layout=True)
        y0, lab = res["starts"], res["label"]
        names = {-1: "diverged", -2: "not periodic (yet)"}
        for k in sorted(set(lab.tolist())):
            sel = lab == k
            name = names.get(k, f"attractor {k} (period-{res['attractors'][k]['n']})" if k >= 0
                             else str(k))  # fmt: skip
            ax.scatter(1e3 * y0[sel, 0], 1e3 * y0[sel, 4], s=10, label=f"{name}: {sel.sum()}")
        ax.set_xlabel("initial x_b [mm]")
        ax.set_ylabel("initial x_f [mm]")
        ax.set_title(f"basins at {speed:g} km/h, h = {1e3 * road.h:g} mm", fontsize=10)
        ax.legend(fontsize=8)
        folder = Path(out)
        files = save_figure(fig, folder / "basins")
        summary["files"] = [str(f) for f in files] + [str(folder / "basins.json")]
        write_text(folder / "basins.json", json.dumps(summary, indent=1))
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(f"{speed:g} km/h: {res['samples']} initial states")
        for i, a in enumerate(summary["attractors"]):
            lo, hi = a["interval_95"]
            click.echo(f"  attractor {i}: period-{a['period']}, {a['count']} ({100 * a['fraction']:.1f} %,"
                       f" 95 % {100 * lo:.1f}-{100 * hi:.1f} %), max|mu| {a['max_modulus']:.4f}, "
                       f"{'stable' if a['stable'] else 'UNSTABLE'}")  # fmt: skip
        for k, v in summary["others"].items():
            if v["count"]:
                click.echo(f"  {k}: {v['count']} ({100 * v['fraction']:.1f} %)")
        for f in summary.get("files", []):
            click.echo(f"wrote {f}")
    return 0
