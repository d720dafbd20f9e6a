"""Named hazard checks: ``@register_check("kb-margin")`` on a class, ``make_checks(names)``.

A check's registered name is its :attr:`HazardCheck.name`, the ``check`` of every
:class:`Hazard` it finds and the ``source`` of every notice edge it adds: the one place a
check's name is written. ``make_checks`` passes each check the dependencies it asks for by
keyword (``monitor``, ``kb``, ``assessor`` ...) and ignores the rest, so a caller builds any
set from one call.
"""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Callable, Iterable, Sequence
from typing import Any, TypeVar

from ggtp.errors import GGTPError

CHECKS: dict[str, type] = {}
"""name -> check class, filled by :func:`register_check` when ``ggtp.hazards.checks`` loads."""
DEFAULT_CHECKS: tuple[str, ...] = ("model", "kb-margin", "action-kb")
"""Every check: the Graphormer's edges, the static KB distance rule and the action KB."""
CHECK_SETS: dict[str, tuple[str, ...]] = {"all": DEFAULT_CHECKS, "none": ()}
"""Names that stand for a set of checks on the command line."""

T = TypeVar("T", bound=type)


class UnknownCheckError(GGTPError, ValueError):
    """A check name nobody registered."""


def register_check(name: str) -> Callable[[T], T]:
    """Class decorator: register a hazard check under ``name`` (and set its ``name``)."""

    def deco(cls: T) -> T:
        if name in CHECKS and CHECKS[name] is not cls:
            raise ValueError(f"hazard check {name!r} is registered twice")
        cls.name = name  # type: ignore[attr-defined]
        CHECKS[name] = cls
        return cls

    return deco


def _load() -> None:
    import ggtp.hazards.checks  # noqa: F401  (registers the built-in checks)


def parse_checks(spec: str | Iterable[str]) -> tuple[str, ...]:
    """Check names from ``"model,kb-margin"``, ``"all"``, ``"none"`` or a list of those;
    an unknown name is an error listing the choices (with a "did you mean")."""
    _load()
    parts = [spec] if isinstance(spec, str) else list(spec)
    out: list[str] = []
    for part in parts:
        for name in (p.strip() for p in str(part).split(",")):
            if not name:
                continue
            if name in CHECK_SETS:
                out.extend(CHECK_SETS[name])
                continue
            if name not in CHECKS:
                close = difflib.get_close_matches(name, list(CHECKS) + list(CHECK_SETS), 1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                choices = ", ".join([*CHECKS, *CHECK_SETS])
                raise UnknownCheckError(f"unknown hazard check {name!r}{hint}; one of {choices}")
            out.append(name)
    return tuple(dict.fromkeys(out))


def make_checks(names: str | Sequence[str] = DEFAULT_CHECKS, **deps: Any) -> list[Any]:
    """Build the named checks; each gets the keyword dependencies its ``__init__`` takes."""
    built = []
    for name in parse_checks(names):
        cls = CHECKS[name]
        params = inspect.signature(cls).parameters
        accepts_all = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        kwargs = {k: v for k, v in deps.items() if accepts_all or k in params}
        built.append(cls(**kwargs))
    return built
