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

    ctx = click.get_current_context(silent=True)
    explicit = kwargs.get("_explicit", set())
    name = kwargs.pop("vehicle_name", "paper")
    changes = {}
    for fld in dataclasses.fields(Vehicle):
        if fld.name == "stop_table":
            continue
        value = kwargs.pop(fld.name)
        src = ctx.get_parameter_source(fld.name) if ctx is not None else None
        given = fld.name in explicit or (src is not None and src.name == "COMMANDLINE")
        if given or name == "paper":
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

        ctx = click.get_current_context(silent=True)
        explicit = kwargs.get("_explicit", set())
        given = [k for k in shape if k in explicit or (ctx is not None and getattr(
            ctx.get_parameter_source(k), "name", "") == "COMMANDLINE")]  # fmt: skip
        if given:
            raise click.UsageError(f"--road replaces the trapezoid flags; drop "
                                   f"{', '.join('--' + g.replace('_', '-') for g in given)}")
        try:
            road = parse_periodic(road_text, kwargs.pop("humps"), kwargs.pop("start"))
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--road") from None
    else:
        road = HumpField(h=shape["hump_height"], S1=shape["hump_length"], S2=shape["gap"],
                         a=shape["ramp"], n_humps=kwargs.pop("humps"),
                         start=kwargs.pop("start"))  # fmt: skip
    kwargs.pop("_explicit", None)
    numerics = Numerics(steps_per_period=kwargs.pop("steps_per_period"),
                        transient=kwargs.pop("transient"), periods=kwargs.pop("periods"))
    return vehicle, road, numerics


# config-file sections and the flags (parameter names) their keys set
_SECTIONS = {
    "vehicle": {**{f.name: f.name for f in dataclasses.fields(Vehicle) if f.name != "stop_table"},
                "preset": "vehicle_name"},
    "road": {"h": "hump_height", "S1": "hump_length", "S2": "gap", "a": "ramp",
             "n_humps": "humps", "start": "start", "road": "road_text"},
    "numerics": {"steps_per_period": "steps_per_period", "transient": "transient",
                 "periods": "periods"},
}  # fmt: skip


def apply_config(path: str, kwargs: dict) -> None:
    """Fill ``kwargs`` from a TOML file with ``[vehicle]``, ``[road]``, ``[numerics]`` tables
    (keys as in the Python API: ``m_b``, ``h``, ``S1``, ``steps_per_period``, ...). Flags given
    on the command line win over the file; unknown keys and wrong types are refused."""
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
    own = {p.name: p for p in ctx.command.params
           if p.name not in {n for sec in _SECTIONS.values() for n in sec.values()}
           and p.name not in ("config_file", "help")}  # fmt: skip
    for section, table in data.items():
        if section == command and isinstance(table, dict):
            _apply_command_table(path, command, table, own, kwargs, ctx)
            continue
        if section not in _SECTIONS or not isinstance(table, dict):
            raise click.BadParameter(f"{path}: unknown section [{section}]; allowed: "
                                     f"{', '.join([*_SECTIONS, command])}",
                                     param_hint="--config")  # fmt: skip
        for key, value in table.items():
            if key not in _SECTIONS[section]:
                raise click.BadParameter(f"{path}: unknown key {section}.{key}; allowed: "
                                         f"{', '.join(_SECTIONS[section])}", param_hint="--config")
            name = _SECTIONS[section][key]
            want = str if name in ("force_law", "vehicle_name", "road_text") else int if name in (
                "steps_per_period", "periods", "humps") else float  # fmt: skip
            ok = isinstance(value, want) or (want is float and isinstance(value, int))
            if isinstance(value, bool) or not ok:
                raise click.BadParameter(f"{path}: {section}.{key} = {value!r} must be a "
                                         f"{want.__name__}", param_hint="--config")
            src = ctx.get_parameter_source(name)
            if src is None or src.name != "COMMANDLINE":
                kwargs[name] = float(value) if want is float else value
                kwargs.setdefault("_explicit", set()).add(name)


def _apply_command_table(path, command, table, own, kwargs, ctx):
    """``[<command>]`` holds the command's own options by their flag names (``out``, ``step``,
    ``profile``, ...), converted and checked as the flags are."""
    by_key = {}
    for pname, param in own.items():
        by_key[pname] = pname
        for opt in getattr(param, "opts", []):
            by_key[opt.lstrip("-").replace("-", "_")] = pname
    for key, value in table.items():
        name = by_key.get(key.replace("-", "_"))
        if name is None:
            allowed = sorted({k for k, v in by_key.items() if k == v or k not in own})
            raise click.BadParameter(f"{path}: unknown key {command}.{key}; allowed: "
                                     f"{', '.join(allowed)}", param_hint="--config")
        try:
            converted = own[name].type_cast_value(ctx, value)
        except click.BadParameter as exc:
            raise click.BadParameter(f"{path}: {command}.{key} = {value!r}: {exc.message}",
                                     param_hint="--config") from None  # fmt: skip
        src = ctx.get_parameter_source(name)
        if src is None or src.name != "COMMANDLINE":
            kwargs[name] = converted


def with_model(f):
    """Decorator: the command receives ``vehicle, road, numerics`` instead of the flags (and
    takes ``--config FILE.toml`` for them)."""

    @model_options
    @click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
                  help="TOML file with [vehicle], [road], [numerics] tables; flags win")
    @functools.wraps(f)
    def wrapper(config_file=None, **kwargs):
        if config_file is not None:
            apply_config(config_file, kwargs)
        vehicle, road, numerics = take_model(kwargs)
        return f(vehicle=vehicle, road=road, numerics=numerics, **kwargs)

    return wrapper
