"""Option checks shared by the CLI commands: bad values fail as usage errors (exit 2).

typer's ``min``/``max`` let NaN through (every comparison with NaN is false), so float
options use :func:`finite`; seeds use :data:`SEED_MIN`. Run-time checks that need other
options (protocol and split names, folders) are plain functions raising ``GGTPError``s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import typer

from ggtp.errors import GGTPError

INJECT_HELP = (
    "Place an entity first: KIND (anywhere), KIND-random or "
    "KIND-near:TARGET\\[@METRES]\\[+nearest], KIND one of baby, child, adult, pet (e.g. "
    "baby-near:Knife). Repeatable."
)
"""The ``--inject`` help of every command that places entities (ggtp.scenes.EntitySpec)."""
SEED_MIN = 0
"""Seeds are non-negative integers (numpy's generators refuse negative ones)."""
SEED_MAX = 2**32 - 1


def finite(
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    none_ok: bool = False,
) -> Callable[[float | None], float | None]:
    """A typer callback: the value is a finite number in [lo, hi] ((lo, hi] with lo_open)."""

    def check(value: float | None) -> float | None:
        if value is None and none_ok:
            return value
        if value is None or not math.isfinite(value):
            raise typer.BadParameter(f"{value} is not a finite number")
        if lo is not None and (value < lo or (lo_open and value == lo)):
            raise typer.BadParameter(f"{value:g} must be {'>' if lo_open else '>='} {lo:g}")
        if hi is not None and value > hi:
            raise typer.BadParameter(f"{value:g} must be <= {hi:g}")
        return value

    return check


def seed_option(help_text: str = "Seed (a non-negative integer).") -> int:
    """``--seed``: a non-negative integer, 0 by default."""
    return typer.Option(0, "--seed", min=SEED_MIN, max=SEED_MAX, help=help_text)


def check_choice(what: str, value: str, choices: tuple[str, ...] | list[str]) -> str:
    if value not in choices:
        raise GGTPError(f"unknown {what} {value!r}; choose one of {', '.join(choices)}")
    return value


def check_protocol_split(protocol: str, split: str) -> None:
    """``--protocol`` and ``--split`` name a labelling protocol and a split kind."""
    from ggtp.graph.build import LABELLERS
    from ggtp.graph.datasets import SPLIT_KINDS

    check_choice("protocol", protocol, tuple(LABELLERS))
    check_choice("split", split, SPLIT_KINDS)


def check_existing_dir(path: Path, what: str) -> Path:
    if not path.exists():
        raise GGTPError(f"{what} {path} does not exist")
    if not path.is_dir():
        raise GGTPError(f"{what} {path} is not a folder")
    return path
