"""``ridechaos explore``: the browser explorer."""

from __future__ import annotations

import socket
import sys

import click


def _free_port(host: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def _initial(path: str) -> dict:
    """Widget values from a config file's [vehicle], [road], [numerics] tables."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise click.BadParameter(f"cannot read {path}: {exc}", param_hint="--config") from None
    veh, road, num = data.get("vehicle", {}), data.get("road", {}), data.get("numerics", {})
    out = {}
    for key, name in (("h", "h"), ("S1", "S1"), ("S2", "S2"), ("a", "a")):
        if key in road:
            out[name] = float(road[key])
    if "force_law" in veh:
        out["law"] = veh["force_law"]
    if "preset" in veh:
        out["vehicle"] = veh["preset"]
    for key, name in (("transient", "transient"), ("periods", "periods"),
                      ("steps_per_period", "steps")):  # fmt: skip
        if key in num:
            out[name] = num[key]
    return out


@click.command()
@click.option("--port", type=click.IntRange(0, 65535), default=0, show_default=True,
              help="port to listen on (0: a free one)")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="address to bind; anything but 127.0.0.1 exposes the explorer to the network")
@click.option("--no-browser", is_flag=True, help="do not open a browser window")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="TOML file with [vehicle], [road], [numerics] tables for the first view")
def explore(port, host, no_browser, config_file):
    """The half car in the browser: the four panels live for any speed, a bifurcation diagram
    to tap and zoom, Floquet multipliers, comfort, and downloads of the data and the
    configuration."""
    try:
        import panel  # noqa: F401
    except ImportError:
        raise click.UsageError("the explorer needs Panel: pip install 'ridechaos[explore]'") from None
    initial = _initial(config_file) if config_file else {}
    if host not in ("127.0.0.1", "localhost"):
        click.echo(f"warning: serving on {host}: anyone who can reach it can use the explorer",
                   err=True)  # fmt: skip
    port = port or _free_port(host)
    click.echo(f"ridechaos explore: http://{host}:{port}/  (Ctrl-C stops)")
    sys.stdout.flush()
    from ridechaos.explore._app import serve

    serve(port, host, show=not no_browser, initial=initial)
    return 0
