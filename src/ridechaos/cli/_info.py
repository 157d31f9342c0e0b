"""``ridechaos info FILE`` and ``ridechaos config --defaults``."""

from __future__ import annotations

import dataclasses
import json
import math

import click

from ridechaos.integrate import Numerics
from ridechaos.model import Vehicle

from ._options import _VEHICLE_HELP


@click.command()
@click.argument("path", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def info(path, as_json):
    """What made a ridechaos file: kind, version, git revision, time, configuration, contents."""
    from ridechaos.io import load_dataset

    try:
        ds = load_dataset(path)
    except (OSError, ValueError) as exc:
        raise click.BadParameter(f"{path} is not a NetCDF file ridechaos can read ({exc})",
                                 param_hint="PATH") from None  # fmt: skip
    attrs = {k: ds.attrs.get(k) for k in ("kind", "ridechaos_version", "git_revision",
                                          "created_utc", "sweep_mode", "force_law")}  # fmt: skip
    cfg = json.loads(ds.attrs["configuration"]) if "configuration" in ds.attrs else None
    dims = {k: int(v) for k, v in ds.sizes.items()}
    if as_json:
        click.echo(json.dumps({**attrs, "dims": dims, "variables": sorted(ds.data_vars),
                               "configuration": cfg}))  # fmt: skip
        return 0
    for k, v in attrs.items():
        if v is not None:
            click.echo(f"{k:18s} {v}")
    click.echo(f"{'dims':18s} " + ", ".join(f"{k}={v}" for k, v in dims.items()))
    click.echo(f"{'variables':18s} " + ", ".join(sorted(ds.data_vars)))
    if cfg is not None:
        click.echo("configuration:")
        click.echo(json.dumps(cfg, indent=1, sort_keys=True))
    return 0


_ROAD_HELP = {"h": "hump height [m]", "S1": "hump length [m]", "S2": "gap between humps [m]",
              "a": "ramp length [m], 0 < a <= S1/2 (omit: S1/4)",
              "n_humps": "number of humps (omit: endless field)",
              "start": "road coordinate of the front axle at t = 0 [m]"}  # fmt: skip
_NUM_HELP = {"steps_per_period": "RK4 steps per excitation period",
             "transient": "simulated time discarded before recording [s]",
             "periods": "stroboscopic samples recorded after the transient"}  # fmt: skip


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    return repr(float(v)) if isinstance(v, float) else str(v)


def defaults_toml() -> str:
    """A complete, commented config file with every model default."""
    from ridechaos.road import HumpField

    lines = ["# ridechaos configuration: use with --config FILE.toml on any command.",
             "# Flags on the command line override these values. SI units.", "", "[vehicle]"]
    veh = Vehicle()
    lines.append('preset = "paper"  # paper | passenger-car: the keys below override its values')
    for f in dataclasses.fields(Vehicle):
        if f.name == "stop_table":
            continue
        v = getattr(veh, f.name)
        if isinstance(v, float) and math.isinf(v):
            lines.append(f"# {f.name} = 0.07  # {_VEHICLE_HELP[f.name]}")
            continue
        note = "preloaded | equilibrium | linear" if f.name == "force_law" else _VEHICLE_HELP[f.name]
        lines.append(f"{f.name} = {_toml_value(v)}  # {note}")
    lines += ["", "[road]"]
    road = HumpField()
    for f in dataclasses.fields(HumpField):
        v = getattr(road, f.name)
        if f.name == "n_humps":
            lines.append(f"# n_humps = 20  # {_ROAD_HELP[f.name]}")
            continue
        lines.append(f"{f.name} = {_toml_value(v)}  # {_ROAD_HELP[f.name]}")
    lines += ["", "[numerics]"]
    num = Numerics()
    for f in dataclasses.fields(Numerics):
        lines.append(f"{f.name} = {_toml_value(getattr(num, f.name))}  # {_NUM_HELP[f.name]}")
    lines += _command_sections()
    return "\n".join(lines) + "\n"


def _command_sections() -> list[str]:
    """Each command's own options, as commented-out ``[<command>]`` tables."""
    import importlib

    from ridechaos.cli._options import _SECTIONS
    from ridechaos.cli._registry import COMMANDS

    model = {n for sec in _SECTIONS.values() for n in sec.values()} | {"config_file", "help"}
    lines = ["", "# Each command's own options may sit in a table named after it; for example:"]
    for name in sorted(COMMANDS):
        module, attr, _ = COMMANDS[name]
        cmd = getattr(importlib.import_module(module), attr)
        params = [p for p in cmd.params if isinstance(p, click.Option) and p.name not in model]
        if not params or name == "config":
            continue
        lines += ["", f"# [{name}]"]
        for p in params:
            key = p.opts[0].lstrip("-").replace("-", "_")
            default = p.default
            if p.is_flag and not isinstance(default, bool):
                default = False  # newer click keeps an "unset" sentinel for flags
            ok = isinstance(default, str | int | float | bool)
            value = _toml_value(default) if ok else ""
            help_text = (p.help or "").replace("\n", " ")
            lines.append(f"# {key} = {value}  # {help_text}" if value else f"# {key} =  # {help_text}")
    return lines


@click.command()
@click.option("--defaults", is_flag=True, required=True,
              help="print a complete commented config file with the defaults")
def config(defaults):
    """Print a complete, commented configuration file (use it with --config FILE.toml)."""
    click.echo(defaults_toml(), nl=False)
    return 0
