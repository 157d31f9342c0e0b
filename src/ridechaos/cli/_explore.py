"""``ridechaos explore``: the browser explorer."""

from __future__ import annotations

import socket
import sys

import click

# the explorer's road is the endless trapezoid field of its four fields
_ROAD_KEYS = {"h": "h", "S1": "S1", "S2": "S2", "a": "a"}
_NUMERICS_KEYS = {"steps_per_period": "steps", "transient": "transient", "periods": "periods"}
_INT_FIELDS = ("steps", "periods", "speeds")


def _free_port(host: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def _resolve(host: str) -> None:
    """Refuse a ``--host`` that does not resolve, before any other network call."""
    try:
        socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        reason = exc.strerror if isinstance(exc, socket.gaierror) else str(exc)
        raise click.BadParameter(f"cannot resolve {host!r}: {reason}", param_hint="--host") from None


def _bad(path: str, text: str):
    return click.BadParameter(f"{path}: {text}", param_hint="--config")


def _number(path, where, value, kind):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (
            kind is int and not isinstance(value, int)):  # fmt: skip
        raise _bad(path, f"{where} = {value!r} must be {'a whole number' if kind is int else 'a number'}")
    return kind(value)


def _initial(path: str) -> dict:
    """Field values (and vehicle parameters) from a config file; every key of every table is
    applied or refused by name.

    ``[vehicle]``: ``preset``, ``force_law`` and any vehicle parameter (applied on top of the
    preset); ``[road]``: ``h``, ``S1``, ``S2``, ``a``; ``[numerics]``: ``steps_per_period``,
    ``transient``, ``periods``; ``[explore]``: ``speed`` (km/h), ``from``, ``to`` (km/h),
    ``speeds``, ``variable``. The values are checked as the page checks its fields.
    """
    import tomllib

    from ridechaos.cli._options import _SECTIONS
    from ridechaos.explore._fields import check
    from ridechaos.explore._files import EXPLORE_KEYS
    from ridechaos.model import STATE_NAMES

    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise _bad(path, f"cannot read it: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise _bad(path, f"not valid TOML: {exc}") from None
    tables = {"vehicle": None, "road": _ROAD_KEYS, "numerics": _NUMERICS_KEYS,
              "explore": EXPLORE_KEYS}  # fmt: skip
    out, overrides = {}, {}
    vehicle_keys = [k for k in _SECTIONS["vehicle"] if k not in ("preset", "force_law")]
    for section, table in data.items():
        if section not in tables or not isinstance(table, dict):
            raise _bad(path, f"unknown section [{section}]; the explorer reads "
                             f"{', '.join(f'[{t}]' for t in tables)}")  # fmt: skip
        for key, value in table.items():
            where = f"{section}.{key}"
            if section == "vehicle":
                if key in ("preset", "force_law"):
                    if not isinstance(value, str):
                        raise _bad(path, f"{where} = {value!r} must be a string")
                    out["vehicle" if key == "preset" else "law"] = value
                elif key in vehicle_keys:
                    overrides[key] = _number(path, where, value, float)
                else:
                    raise _bad(path, f"unknown key {where}; allowed: preset, force_law, "
                                     f"{', '.join(vehicle_keys)}")  # fmt: skip
                continue
            allowed = tables[section]
            if key not in allowed:
                known = key in _SECTIONS.get(section, {})
                what = f"{where} is not taken by the explorer" if known else f"unknown key {where}"
                raise _bad(path, f"{what}; allowed in [{section}]: {', '.join(allowed)}")
            name = allowed[key]
            if name == "var":
                if value not in STATE_NAMES:
                    raise _bad(path, f"{where} = {value!r}; allowed: {', '.join(STATE_NAMES)}")
                out[name] = value
            else:
                out[name] = _number(path, where, value, int if name in _INT_FIELDS else float)
    _check(path, out, overrides, check)
    if overrides:
        out["overrides"] = overrides
    return out


def _check(path, out, overrides, check):
    """Refuse what the page would refuse, naming the file's key (not the page's field)."""
    from ridechaos.explore._fields import DEFAULTS, window_errors
    from ridechaos.explore._files import EXPLORE_KEYS

    values, errors = check({**DEFAULTS, **out}, overrides)
    errors.update({k: v for k, v in window_errors(values).items() if k not in errors})
    names = {**{v: f"road.{k}" for k, v in _ROAD_KEYS.items()},
             **{v: f"numerics.{k}" for k, v in _NUMERICS_KEYS.items()},
             **{v: f"explore.{k}" for k, v in EXPLORE_KEYS.items()}, "vehicle": "[vehicle]",
             "law": "vehicle.force_law"}  # fmt: skip
    for field, msg in errors.items():
        raise _bad(path, f"{names.get(field, field)}: {msg}")


@click.command()
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="port to listen on (0: a free one)")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="address to bind; anything but 127.0.0.1 exposes the explorer to the network")
@click.option("--no-browser", is_flag=True, help="do not open a browser window")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="TOML file with [vehicle], [road], [numerics] tables and an [explore] table "
                   "(speed, from, to, speeds, variable) for the first view; the explorer's "
                   "TOML download is such a file")
def explore(port, host, no_browser, config_file):
    """The half car in the browser: the four panels live for any speed, a bifurcation diagram
    to tap and zoom, Floquet multipliers, comfort, and downloads of the data and the
    configuration. SIGTERM or Ctrl-C stops the server (exit status 0)."""
    try:
        import panel  # noqa: F401
    except ImportError:
        raise click.UsageError("the explorer needs Panel: pip install 'ridechaos[explore]'") from None
    initial = _initial(config_file) if config_file else {}
    _resolve(host)
    if host not in ("127.0.0.1", "localhost"):
        click.echo(f"warning: serving on {host}: anyone who can reach it can use the explorer",
                   err=True)  # fmt: skip
    try:
        port = port or _free_port(host)
    except OSError as exc:
        raise click.BadParameter(f"cannot listen on {host}: {exc.strerror}",
                                 param_hint="--host") from None  # fmt: skip
    click.echo(f"ridechaos explore: http://{host}:{port}/  (Ctrl-C stops)")
    sys.stdout.flush()
    from ridechaos.explore._app import serve

    try:
        signum = serve(port, host, show=not no_browser, initial=initial)
    except OSError as exc:
        raise click.ClickException(f"cannot serve on {host}:{port}: {exc.strerror}") from None
    if signum is not None:
        click.echo("ridechaos explore: stopped", err=True)
    return 0
