"""``ridechaos`` command group and its entry point.

Bad input exits with code 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import importlib
import sys

import click

from ridechaos._version import __version__
from ridechaos.cli._registry import COMMANDS


class InputError(click.ClickException):
    exit_code = 2


class LazyGroup(click.Group):
    """A group that imports a command's module only when that command runs or shows its help;
    the group's own help lists the commands from the registry's one-line helps."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[name]
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx, formatter):
        rows = [(name, short) for name, (_, _, short) in COMMANDS.items()]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="ridechaos")
def cli():
    """Nonlinear dynamics of a half car crossing consecutive speed-control humps."""


def main(argv=None) -> int:
    """Console entry point: run the CLI, turning every input error into one line and exit 2."""
    try:
        rv = cli.main(args=argv, prog_name="ridechaos", standalone_mode=False)
    except click.exceptions.NoArgsIsHelpError as exc:  # pragma: no cover - click >= 8.2
        click.echo(exc.ctx.get_help())
        return 0
    except click.UsageError as exc:
        msg = exc.format_message()
        hint = f" (see 'ridechaos {exc.ctx.command_path.split(' ', 1)[1]} --help')" if (
            exc.ctx is not None and " " in exc.ctx.command_path) else ""  # fmt: skip
        click.echo(f"ridechaos: error: {msg}{hint}", err=True)
        return 2
    except (ValueError, click.ClickException) as exc:
        text = exc.format_message() if isinstance(exc, click.ClickException) else str(exc)
        click.echo(f"ridechaos: error: {text}", err=True)
        return 2
    except click.exceptions.Abort as exc:
        if isinstance(exc.__cause__, KeyboardInterrupt):  # click turns Ctrl-C into Abort
            click.echo("ridechaos: interrupted; every file written is complete", err=True)
            return 130
        click.echo("ridechaos: aborted", err=True)
        return 1
    except KeyboardInterrupt:
        click.echo("ridechaos: interrupted; every file written is complete", err=True)
        return 130
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
