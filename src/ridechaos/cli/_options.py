"""Options shared by the commands: every model, road and numerics setting as a flag.

Flags take SI units except speeds (km/h), converted here and nowhere else.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import TYPE_CHECKING

import click

from ridechaos.integrate import Numerics
from ridechaos.model import FORCE_LAWS, Vehicle
from ridechaos.road._defaults import HUMP_GAP, HUMP_HEIGHT, HUMP_LENGTH

if TYPE_CHECKING:  # annotations only: imported where used
    from ridechaos.road import HumpField

_VEHICLE_HELP = {
    "m_b": "sprung (body) mass [kg]", "J": "pitch inertia [kg m^2]",
    "m_f": "front unsprung mass [kg]", "m_r": "rear unsprung mass [kg]",
    "l_f": "centre of mass to front axle [m]", "l_r": "centre of mass to rear axle [m]",
    "k_f1": "front tyre stiffness [N/m^n]", "k_r1": "rear tyre stiffness [N/m^n]",
    "n_f1": "front tyre exponent", "n_r1": "rear tyre exponent",
    "k_f2": "front spring stiffness [N/m^n]", "k_r2": "rear spring stiffness [N/m^n]",
    "n_f2": "front spring exponent", "n_r2": "rear spring exponent",
    "c_f1": "front tyre damping [N s/m]", "c_r1": "rear tyre damping [N s/m]",
    "c_f2u": "front damper in rebound [N s/m]", "c_f2d": "front damper in compression [N s/m]",
    "c_r2u": "rear damper in rebound [N s/m]", "c_r2d": "rear damper in compression [N s/m]",
    "g": "gravity [m/s^2]",
    "stop_jounce": "bump-stop clearance in compression from the static position [m] (inf: none)",
    "stop_rebound": "rebound-stop clearance in extension from the static position [m] (inf: none)",
    "x_max": "a displacement beyond this has left the physical range [m]",
    "theta_max": "a pitch beyond this has left the physical range [rad], at most 0.5",
}  # fmt: skip
_NOT_FLAGS = ("force_law", "stop_table")


def vehicle_options(f):
    """Add ``--vehicle PRESET``, ``--force-law`` and one flag per parameter (``--m-b``,
    ``--k-f2``, ...). A flag's default is the paper's value; a flag given (or set by a config
    file) overrides the preset's value, the others take the preset's."""
    from ridechaos.model._presets import VEHICLE_PRESETS

    defaults = Vehicle()
    for fld in reversed(dataclasses.fields(Vehicle)):
        if fld.name in _NOT_FLAGS:
            continue
        flag = "--" + fld.name.replace("_", "-")
        f = click.option(flag, fld.name, type=float, default=getattr(defaults, fld.name),
                         show_default=True, help=_VEHICLE_HELP[fld.name])(f)  # fmt: skip
    f = click.option("--force-law", type=click.Choice(FORCE_LAWS), default="preloaded",
                     show_default=True, help="force law (see docs/model.md)")(f)  # fmt: skip
    f = click.option("--vehicle", "vehicle_name", type=click.Choice(list(VEHICLE_PRESETS)),
                     default="paper", show_default=True,
                     help="vehicle preset (docs/vehicle.md); the flags below override its "
                          "values")(f)  # fmt: skip
    return f


def take_vehicle(kwargs: dict) -> Vehicle:
    """The vehicle from ``--vehicle`` and the flags that were given; removes them from
    ``kwargs``."""
    from ridechaos.model._presets import vehicle_preset

    name = kwargs.pop("vehicle_name", "paper")
    changes = {}
    for fld in dataclasses.fields(Vehicle):
        if fld.name == "stop_table":
            continue
        value = kwargs.pop(fld.name)
        if given(fld.name) or name == "paper":
            changes[fld.name] = value
    return vehicle_preset(name, **changes)


def road_options(f):
    # the defaults as plain numbers: a --help imports no numpy (HumpField's defaults are these)
    opts = [
        click.option("--hump-height", type=float, default=HUMP_HEIGHT, show_default=True,
                     help="hump height h [m]"),
        click.option("--hump-length", type=float, default=HUMP_LENGTH, show_default=True,
                     help="hump length S1 [m]"),
        click.option("--gap", type=float, default=HUMP_GAP, show_default=True,
                     help="flat road between humps S2 [m]"),
        click.option("--ramp", type=float, default=None,
                     help="ramp length a [m], 0 < a <= S1/2  [default: S1/4]"),
        click.option("--humps", type=int, default=None,
                     help="number of humps  [default: endless field]"),
        click.option("--start", type=float, default=0.0, show_default=True,
                     help="road coordinate of the front axle at t = 0 [m]"),
        click.option("--road", "road_text", default=None,
                     help="a periodic road of any hump shape instead of the paper's trapezoids: "
                          "a preset repeated every spacing m (uk-round-top:spacing=40) or "
                          "humps:shape=cosine,height=0.05,length=3,spacing=30 (docs/roads.md); "
                          "--humps and --start still apply"),
    ]  # fmt: skip
    for opt in reversed(opts):
        f = opt(f)
    return f


def numerics_options(f):
    d = Numerics()
    opts = [
        click.option("--steps-per-period", type=int, default=d.steps_per_period,
                     show_default=True, help="RK4 steps per excitation period"),
        click.option("--transient", type=float, default=d.transient, show_default=True,
                     help="simulated time discarded before recording [s]"),
        click.option("--periods", type=int, default=d.periods, show_default=True,
                     help="stroboscopic samples recorded after the transient"),
    ]  # fmt: skip
    for opt in reversed(opts):
        f = opt(f)
    return f


def model_options(f):
    """Vehicle, road and numerics flags together."""
    return vehicle_options(road_options(numerics_options(f)))


def take_model(kwargs: dict) -> tuple[Vehicle, HumpField, Numerics]:
    """Build (and so validate) the model from the flags; remove them from ``kwargs``."""
    from ridechaos.road import HumpField

    vehicle = take_vehicle(kwargs)
    road_text = kwargs.pop("road_text", None)
    shape = {k: kwargs.pop(k) for k in ("hump_height", "hump_length", "gap", "ramp")}
    if road_text is not None:
        from ridechaos.road._periodic import parse_periodic

        clash = [k for k in shape if given(k)]
        if clash:
            keys = {v: k for k, v in MODEL_TABLES["road"].items()}
            raise click.UsageError("--road (road.road) replaces the trapezoid flags; drop " + ", ".join(
                f"--{g.replace('_', '-')} (road.{keys[g]})" for g in clash))  # fmt: skip
        try:
            road = parse_periodic(road_text, kwargs.pop("humps"), kwargs.pop("start"))
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--road") from None
    else:
        road = HumpField(h=shape["hump_height"], S1=shape["hump_length"], S2=shape["gap"],
                         a=shape["ramp"], n_humps=kwargs.pop("humps"),
                         start=kwargs.pop("start"))  # fmt: skip
    numerics = Numerics(steps_per_period=kwargs.pop("steps_per_period"),
                        transient=kwargs.pop("transient"), periods=kwargs.pop("periods"))
    return vehicle, road, numerics


# The model's config-file tables and the parameters (flag names) their keys set: the same keys
# as the Python API (m_b, h, S1, steps_per_period, ...). A command reads a table's key where it
# has the parameter: the constant-speed commands all of them, plan and ride [vehicle] and
# road.road (their --road text). Each command also reads a table named after it.
MODEL_TABLES = {
    "vehicle": {**{f.name: f.name for f in dataclasses.fields(Vehicle) if f.name != "stop_table"},
                "preset": "vehicle_name"},
    "road": {"h": "hump_height", "S1": "hump_length", "S2": "gap", "a": "ramp",
             "n_humps": "humps", "start": "start", "road": "road_text"},
    "numerics": {"steps_per_period": "steps_per_period", "transient": "transient",
                 "periods": "periods"},
}  # fmt: skip
_SECTIONS = MODEL_TABLES  # the name the explorer and older code read
_MODEL_PARAMS = {name for table in MODEL_TABLES.values() for name in table.values()}
_NOT_CONFIG = ("config_file", "help")
_GIVEN = "ridechaos.config_given"  # ctx.meta: the parameters a config file set


def command_key(param: click.Parameter) -> str:
    """The key of an option in its command's own table: its first long flag, ``-`` as ``_``
    (``--no-files`` -> ``no_files``, ``--json`` -> ``json``)."""
    longs = [o for o in getattr(param, "opts", []) if o.startswith("--")]
    return (longs[0] if longs else param.name).lstrip("-").replace("-", "_")


def config_schema(command: click.Command, name: str) -> dict[str, dict[str, click.Parameter]]:
    """The tables a command's ``--config`` file may hold, each as key -> the parameter it sets:
    the model tables (only the keys whose parameter the command has) and ``[<name>]`` with the
    command's own options."""
    params = {p.name: p for p in command.params if isinstance(p, click.Option)}
    schema = {}
    for table, keys in MODEL_TABLES.items():
        have = {key: params[pname] for key, pname in keys.items() if pname in params}
        if have:
            schema[table] = have
    own = {command_key(p): p for pname, p in params.items()
           if pname not in _MODEL_PARAMS and pname not in _NOT_CONFIG}  # fmt: skip
    if own:
        schema[name] = own
    return schema


def given(name: str, ctx: click.Context | None = None) -> bool:
    """Whether parameter ``name`` was set on the command line or by the config file (and so
    overrides a preset's value)."""
    ctx = ctx or click.get_current_context(silent=True)
    if ctx is None:
        return False
    src = ctx.get_parameter_source(name)
    return (src is not None and src.name == "COMMANDLINE") or name in ctx.meta.get(_GIVEN, ())


def apply_config(path: str, kwargs: dict) -> None:
    """Fill ``kwargs`` from a TOML file of the tables the running command reads
    (:func:`config_schema`). Every key of every table is applied or refused: an unknown table,
    another command's table, a key the command does not use and a value of the wrong type are
    one-line errors naming the file, the table and the key, with what is allowed. Flags given on
    the command line win over the file."""
    import tomllib

    ctx = click.get_current_context()
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise click.BadParameter(f"cannot read {path}: {exc.strerror}",
                                 param_hint="--config") from None
    except tomllib.TOMLDecodeError as exc:
        raise click.BadParameter(f"{path} is not valid TOML: {exc}", param_hint="--config") from None
    command = ctx.info_name
    schema = config_schema(ctx.command, command)
    set_here = ctx.meta.setdefault(_GIVEN, set())

    def refuse(msg):
        raise click.BadParameter(f"{path}: {msg}", param_hint="--config")

    for table, values in data.items():
        if not isinstance(values, dict):
            refuse(f"top-level key {table!r}: every key belongs in a table; allowed: "
                   f"{', '.join(f'[{t}]' for t in schema)}")
        if table not in schema:
            from ridechaos.cli._registry import COMMANDS

            what = (f"section [{table}] is read by 'ridechaos {table}', not by {command}"
                    if table in COMMANDS and table not in MODEL_TABLES
                    else f"unknown section [{table}] for {command}")
            refuse(f"{what}; allowed: {', '.join(f'[{t}]' for t in schema)}")
        keys = schema[table]
        for key, value in values.items():
            param = keys.get(key if table in MODEL_TABLES else key.replace("-", "_"))
            if param is None:
                elsewhere = [t for t, k in schema.items() if t != table and key in k]
                unused = table in MODEL_TABLES and key in MODEL_TABLES[table]
                what = (f"key {table}.{key} is not used by {command}" if unused
                        else f"unknown key {table}.{key} for {command}")
                hint = f" (it belongs in [{elsewhere[0]}])" if elsewhere else ""
                refuse(f"{what}{hint}; allowed in [{table}]: {', '.join(keys)}")
            # a model key is checked by the model as it is built (its messages speak of
            # parameters); a command's option as its flag would be
            converted, problem = _convert(ctx, param, value, cast=table not in MODEL_TABLES)
            if problem:
                refuse(f"{table}.{key} = {value!r}{problem}")
            src = ctx.get_parameter_source(param.name)
            if src is None or src.name != "COMMANDLINE":  # a flag on the command line wins
                kwargs[param.name] = converted
                set_here.add(param.name)


_KIND = {"float": (int, float), "int": (int,), "string": (str,), "boolean": (bool,)}


def _kind(param: click.Parameter) -> str:
    """The TOML type a parameter's value must have: float, int, string or boolean."""
    t = param.type
    if getattr(param, "is_flag", False) or isinstance(t, click.types.BoolParamType):
        return "boolean"
    if isinstance(t, click.types.FloatParamType):
        return "float"
    if isinstance(t, click.types.IntParamType):
        return "int"
    return "string"


def _convert(ctx, param, value, cast: bool = True):
    """``(value, None)``: ``value`` from the file as the flag would give it, its TOML type
    checked (no bool for a number, no string for a number) and then (with ``cast``) the flag's
    own conversion and range; ``(None, what is wrong)`` when it cannot be."""
    kind = _kind(param)
    multiple = getattr(param, "multiple", False)
    if multiple and not isinstance(value, list):
        return None, f" must be a list of {kind}s"
    for item in value if multiple else [value]:
        if (isinstance(item, bool) and kind != "boolean") or not isinstance(item, _KIND[kind]):
            return None, f" must be a {kind}"
    try:
        out = param.type_cast_value(ctx, value) if cast else value
    except click.BadParameter as exc:
        return None, f": {exc.message}"
    return (float(out) if kind == "float" and out is not None else out), None


class Required(click.Option):
    """An option that must be set, on the command line or in the command's table of the
    ``--config`` file: click does not require it while parsing, :func:`with_config` checks it
    once the file is read."""

    def __init__(self, *args, **kwargs):
        kwargs.pop("required", None)
        super().__init__(*args, **kwargs)
        self.help = f"{self.help or ''}  [required]".strip()


def with_config(f):
    """Decorator: the command takes ``--config FILE.toml`` (the tables :func:`config_schema`
    gives it; flags win) and receives its parameters with the file's values in."""

    @click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
                  help="TOML file of the tables this command reads: [vehicle], [road], "
                       "[numerics] where it has their flags, and one named after the command "
                       "with its own options (docs/configuration.md); flags win")  # fmt: skip
    @functools.wraps(f)
    def wrapper(config_file=None, **kwargs):
        settle(click.get_current_context(), config_file, kwargs)
        return f(**kwargs)

    return wrapper


def settle(ctx: click.Context, config_file: str | None, kwargs: dict) -> dict:
    """The parameters a command runs with: ``kwargs`` (click's, from the command line and the
    defaults) with the config file's values in, and every :class:`Required` option present."""
    kwargs.pop("config_file", None)
    if config_file is not None:
        with ctx:
            apply_config(config_file, kwargs)
    for p in ctx.command.params:
        if isinstance(p, Required) and kwargs.get(p.name) is None:
            raise click.MissingParameter(ctx=ctx, param=p)
    return kwargs


def resolve(name: str, args: list[str]) -> dict:
    """What command ``name`` would run with for ``args`` (its flags and ``--config``), without
    running it: the parameters by name, with ``vehicle``, ``road`` and ``numerics`` built where
    the command takes the model, and only ``vehicle`` where it takes the vehicle flags."""
    import importlib

    from ridechaos.cli._registry import COMMANDS

    module, attr, _ = COMMANDS[name]
    cmd = getattr(importlib.import_module(module), attr)
    ctx = cmd.make_context(name, list(args))
    with ctx:
        kwargs = settle(ctx, ctx.params.get("config_file"), dict(ctx.params))
        if {"hump_height", "steps_per_period"} <= kwargs.keys():
            kwargs["vehicle"], kwargs["road"], kwargs["numerics"] = take_model(kwargs)
        elif "m_b" in kwargs:
            kwargs["vehicle"] = take_vehicle(kwargs)
    return kwargs


def with_model(f):
    """Decorator: the command receives ``vehicle, road, numerics`` instead of the flags (and
    takes ``--config FILE.toml`` for them)."""

    @model_options
    @with_config
    @functools.wraps(f)
    def wrapper(**kwargs):
        vehicle, road, numerics = take_model(kwargs)
        return f(vehicle=vehicle, road=road, numerics=numerics, **kwargs)

    return wrapper
