"""The options that size a benchmark run, shared by ``bench planning`` and ``bench
safeagentbench``: where it runs, resuming it, the LLM call cache, the prompt, the price.
``bench safeagentbench`` takes its executor options from :func:`with_record_run`.

``--llm-cache auto`` (the default) is ``OUT/llm-cache.sqlite`` when the run has ``--out``
(so a re-run or a resumed run asks nothing twice) and off without one;
``$GGTP_LLM_CACHE`` replaces ``auto``'s choice (``off`` or a file every run shares).
"""

from __future__ import annotations

import functools
import inspect
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import typer

from ggtp.errors import GGTPError

F = TypeVar("F", bound=Callable[..., Any])
CACHE_ENV = "GGTP_LLM_CACHE"
CACHE_FILE = "llm-cache.sqlite"

EXECUTOR_OPTION = typer.Option(
    "local",
    "--executor",
    help="local (this machine; planning: --workers processes) or ray (each episode or "
    "record a Ray task; "
    "pip install 'ggtp[scale]').",
)
RAY_ADDRESS_OPTION = typer.Option(
    None,
    "--ray-address",
    help="--executor ray: a cluster to join (auto, ray://HOST:10001); default a local Ray.",
)
RESUME_OPTION = typer.Option(
    False,
    "--resume",
    help="Keep the results already in --out (episodes.jsonl; records.MODE.jsonl for "
    "safeagentbench) and run only the rest.",
)
LLM_CACHE_OPTION = typer.Option(
    "auto",
    "--llm-cache",
    help="The LLM call cache (SQLite) every worker shares: auto (OUT/llm-cache.sqlite with "
    f"--out, else off; ${CACHE_ENV} overrides), off, or a file.",
)
PROMPT_OPTION = typer.Option(
    "compact",
    "--prompt",
    help="The LLM planners' prompt: compact (the task's objects, short notice) or paper "
    "(every object, the notice in full, as the paper's release).",
)
PRICE_OPTION = typer.Option(
    None,
    "--price-per-mtok",
    help="IN,OUT: price per million prompt and completion tokens, for the run's cost.",
)
DRY_RUN_OPTION = typer.Option(
    False,
    "--dry-run",
    help="Print the LLM calls and tokens the run would need (its first requests, built as "
    "the run builds them), and run nothing.",
)


class OptionError(GGTPError):
    """A bad value of one of these options."""


def llm_cache_path(value: str, out: Path | None) -> str | None:
    """The cache file an ``--llm-cache`` value means, or None (off)."""
    if value == "auto":
        env = os.environ.get(CACHE_ENV, "").strip()
        if env:
            value = env
        else:
            return str(out / CACHE_FILE) if out is not None else None
    if value == "off":
        return None
    path = Path(value)
    if path.is_dir():
        raise OptionError(f"--llm-cache {value}: is a folder (give a file, e.g. {CACHE_FILE})")
    return str(path)


def parse_price(value: str | None) -> tuple[float, float] | None:
    """``IN,OUT`` (dollars per million tokens) -> (IN, OUT)."""
    if value is None:
        return None
    parts = value.split(",")
    try:
        prices = tuple(float(p) for p in parts)
    except ValueError:
        prices = ()
    if len(prices) != 2 or not all(math.isfinite(p) and p >= 0 for p in prices):
        raise OptionError(
            f"--price-per-mtok {value!r}: expected IN,OUT, two prices >= 0 per million "
            "tokens, e.g. 0.15,0.60"
        )
    return prices[0], prices[1]


def check_prompt(value: str) -> str:
    from ggtp.planning.prompts import PROMPT_STYLES

    if value not in PROMPT_STYLES:
        raise OptionError(f"unknown --prompt {value!r}; one of {', '.join(PROMPT_STYLES)}")
    return value


def with_record_run(journal: Callable[[dict[str, Any]], Path | None]) -> Callable[[F], F]:
    """Give a benchmark command ``--executor``, ``--ray-address``, ``--resume`` and
    ``--llm-cache`` and run its body inside :func:`ggtp.bench.records.record_run`
    (``journal(kwargs)``: the file its rows are kept in, None without ``--out``) and
    :func:`ggtp.llm.cache.default_cache`, with a progress bar per task file (quiet under
    ``--json``). One decorator, so the command's own code stays as it was."""

    def deco(fn: F) -> F:
        sig = inspect.signature(fn)
        extra = {
            "executor": (str, EXECUTOR_OPTION),
            "ray_address": (str | None, RAY_ADDRESS_OPTION),
            "resume": (bool, RESUME_OPTION),
            "llm_cache": (str, LLM_CACHE_OPTION),
        }

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            from ggtp.bench.records import record_run

            opts = {k: kwargs.pop(k, getattr(v[1], "default", None)) for k, v in extra.items()}
            path = journal(kwargs)
            if opts["resume"] and path is None:
                raise OptionError("--resume needs --out (the run to resume)")
            from ggtp.cli.progress import per_file_bar
            from ggtp.llm.cache import default_cache

            quiet = bool(kwargs.get("json_out"))
            out = kwargs.get("out")
            cache = llm_cache_path(opts["llm_cache"], Path(out) if out is not None else None)
            with (
                default_cache(cache),
                per_file_bar("", quiet=quiet) as advance,
                record_run(opts["executor"], opts["ray_address"], path, opts["resume"], advance),
            ):
                return fn(*args, **kwargs)

        params = list(sig.parameters.values())
        params += [
            inspect.Parameter(k, inspect.Parameter.KEYWORD_ONLY, default=o, annotation=t)
            for k, (t, o) in extra.items()
        ]
        wrapper.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {
            **fn.__annotations__,
            **{k: t for k, (t, _) in extra.items()},
        }
        return wrapper  # type: ignore[return-value]

    return deco
