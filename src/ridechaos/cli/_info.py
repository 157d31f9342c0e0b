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


def defaults_toml(command: str | None = None) -> str:
    """A complete, commented config file with every model default: for every command (each
    reads only the tables and keys of its own schema, ``docs/configuration.md``), or for
    ``command`` alone (only the tables and keys it reads)."""
    from ridechaos.road import HumpField

    schema = None
    if command is not None:
        from ridechaos.cli._options import config_schema

        schema = config_schema(_command(command), command)
    head = (f"# ridechaos configuration for 'ridechaos {command} --config FILE.toml'." if command
            else "# ridechaos configuration: use with --config FILE.toml. Each command reads the "
            "tables and keys\n# of its schema and refuses any other (docs/configuration.md); "
            "'ridechaos config --defaults\n# --command NAME' prints the file of one command.")
    lines = [head, "# Flags on the command line override these values. SI units."]
    if schema is None or "vehicle" in schema:
        lines += ["", "[vehicle]"]
        veh = Vehicle()
        lines.append('preset = "paper"  # paper | passenger-car: the keys below override its values')
        for f in dataclasses.fields(Vehicle):
            if f.name == "stop_table":
                continue
            v = getattr(veh, f.name)
            if isinstance(v, float) and math.isinf(v):
                lines.append(f"# {f.name} = 0.07  # {_VEHICLE_HELP[f.name]}")
                continue
            note = ("preloaded | equilibrium | linear" if f.name == "force_law"
                    else _VEHICLE_HELP[f.name])  # fmt: skip
            lines.append(f"{f.name} = {_toml_value(v)}  # {note}")
    road_keys = set(schema["road"]) if schema and "road" in schema else set()
    if schema is None or road_keys - {"road"}:
        lines += ["", "[road]"]
        road = HumpField()
        for f in dataclasses.fields(HumpField):
            v = getattr(road, f.name)
            if f.name == "n_humps":
                lines.append(f"# n_humps = 20  # {_ROAD_HELP[f.name]}")
                continue
            lines.append(f"{f.name} = {_toml_value(v)}  # {_ROAD_HELP[f.name]}")
        lines.append('# road = "uk-round-top:spacing=40"  # a periodic road of any hump shape '
                     "instead of h, S1, S2, a (docs/roads.md)")  # fmt: skip
    elif road_keys:
        default = schema["road"]["road"].default
        lines += ["", "[road]", f"road = {_toml_value(default)}  # the road (docs/roads.md)"]
    if schema is None or "numerics" in schema:
        lines += ["", "[numerics]"]
        num = Numerics()
        for f in dataclasses.fields(Numerics):
            lines.append(f"{f.name} = {_toml_value(getattr(num, f.name))}  # {_NUM_HELP[f.name]}")
    lines += _command_sections(command)
    return "\n".join(lines) + "\n"


def _command(name: str) -> click.Command:
    import importlib

    from ridechaos.cli._registry import COMMANDS

    module, attr, _ = COMMANDS[name]
    return getattr(importlib.import_module(module), attr)


def config_commands() -> list[str]:
    """The commands that take ``--config`` (the explorer reads its own first view from one)."""
    from ridechaos.cli._registry import COMMANDS

    return [n for n in COMMANDS if n != "explore"
            and any(p.name == "config_file" for p in _command(n).params)]  # fmt: skip


def _command_sections(only: str | None = None) -> list[str]:
    """Each command's own options (or ``only``'s), as commented-out ``[<command>]`` tables."""
    from ridechaos.cli._options import config_schema

    lines = ["", "# Each command's own options may sit in a table named after it; for example:"]
    for name in [only] if only else config_commands():
        own = config_schema(_command(name), name).get(name, {})
        if not own:
            continue
        lines += ["", f"# [{name}]"]
        for key, p in own.items():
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
@click.option("--command", "command", default=None, metavar="NAME",
              help="only the tables and keys this command reads (simulate, plan, ...)")
def config(defaults, command):
    """Print a complete, commented configuration file (use it with --config FILE.toml)."""
    if command is not None and command not in config_commands():
        raise click.BadParameter(f"{command!r} is not a command this file is for; allowed: "
                                 f"{', '.join(config_commands())}", param_hint="--command")
    click.echo(defaults_toml(command), nl=False)
    return 0
