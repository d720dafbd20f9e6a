"""The ``ggtp`` command: one typer app; each command group lives in its own module.

:func:`main` is the CLI's single error path: a :class:`GGTPError` or a usage error (unknown
command or option, bad value) becomes one line on stderr and exit 2; anything else is a bug
and also one line, exit 1, with the traceback only under ``GGTP_DEBUG=1``.
"""

from __future__ import annotations

import os
import sys
import traceback

import typer
from typer._click import exceptions as click_exc

from ggtp import __version__
from ggtp.cli import bench, data, demo, eval, guard, kb, kb_llm, scenes, sim, train
from ggtp.cli import llm as llm_command
from ggtp.cli import run as run_command
from ggtp.cli.output import JSON_OPTION, print_error, print_json
from ggtp.errors import GGTPError

DEBUG_ENV = "GGTP_DEBUG"
USAGE_EXIT = 2
BUG_EXIT = 1

app = typer.Typer(
    name="ggtp",
    help="Graphormer-guided, risk-aware task planning for household robots.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
app.add_typer(scenes.app, name="scenes")
app.add_typer(sim.app, name="sim")
kb_llm.register(kb.app)  # annotate / merge / diff beside stats / show
app.add_typer(kb.app, name="kb")
app.add_typer(data.app, name="data")
app.add_typer(eval.app, name="eval")
app.add_typer(bench.app, name="bench")
app.add_typer(llm_command.app, name="llm")
app.add_typer(guard.app, name="guard")
app.command("demo")(demo.demo)
app.command("run")(run_command.run)
app.command("train")(train.train)


@app.command("version")
def version(json_out: bool = JSON_OPTION) -> None:
    """Print the installed GGTP version."""
    if json_out:
        print_json({"name": "ggtp", "version": __version__})
    else:
        typer.echo(__version__)


def _debug() -> bool:
    return os.environ.get(DEBUG_ENV, "").strip() not in ("", "0")


def _usage_message(exc: click_exc.UsageError) -> str:
    """click's message, prefixed with the command it is about (``ggtp scenes show: ...``)."""
    where = exc.ctx.command_path if exc.ctx is not None else "ggtp"
    hint = f" (see '{where} --help')" if exc.ctx is not None else ""
    return f"{where}: {exc.format_message()}{hint}"


def run(argv: list[str] | None = None) -> int:
    """Run the CLI and return its exit code; every failure is reported here, once."""
    try:
        code = app(args=argv, prog_name="ggtp", standalone_mode=False)
    except click_exc.NoArgsIsHelpError as exc:  # `ggtp` / `ggtp sim` alone: show the help
        sys.stdout.write(exc.format_message() + "\n")
        return USAGE_EXIT
    except click_exc.UsageError as exc:
        _report(exc, _usage_message(exc))
        return USAGE_EXIT
    except GGTPError as exc:
        _report(exc, str(exc) or type(exc).__name__)
        return int(getattr(exc, "exit_code", USAGE_EXIT))
    except click_exc.ClickException as exc:
        _report(exc, exc.format_message())
        return int(exc.exit_code)
    except (typer.Abort, KeyboardInterrupt) as exc:
        _report(exc, "interrupted")
        return 130
    except RecursionError as exc:  # a bug, but one that deep input can trigger anywhere
        _report(exc, f"input nested too deeply to process ({exc})")
        return BUG_EXIT
    except Exception as exc:  # a bug: say so in one line, traceback on request
        hint = "" if _debug() else f"; set {DEBUG_ENV}=1 for the traceback"
        _report(exc, f"internal error ({type(exc).__name__}: {exc}){hint}")
        return BUG_EXIT
    return code if isinstance(code, int) else 0


def _report(exc: BaseException, message: str) -> None:
    if _debug():
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
    print_error(message)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point (``ggtp`` and ``python -m ggtp``)."""
    sys.exit(run(argv))
