"""One progress bar for every long command: done / total, rate, elapsed and time left.

``with progress_bar("episodes", total, quiet=json_out) as advance: advance(done)`` draws
a rich bar on stderr (stdout stays for results and ``--json``); ``quiet`` draws nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


class RateColumn(TextColumn):
    """Items per second (or seconds per item when slower than one a second)."""

    def __init__(self, unit: str) -> None:
        super().__init__("")
        self.unit = unit

    def render(self, task):  # type: ignore[no-untyped-def]
        from rich.text import Text

        speed = task.finished_speed or task.speed
        if not speed:
            return Text(f"- {self.unit}/s", style="progress.data.speed")
        if speed >= 1:
            return Text(f"{speed:.1f} {self.unit}/s", style="progress.data.speed")
        return Text(f"{1 / speed:.1f} s/{self.unit}", style="progress.data.speed")


@contextmanager
def progress_bar(
    what: str, total: int | None, *, quiet: bool = False, unit: str = "it"
) -> Iterator[Callable[[int], None]]:
    """A callable ``advance(done, total=None)`` that moves the bar to ``done``."""
    if quiet:
        yield lambda done, total=None: None
        return
    console = Console(stderr=True)
    if not console.is_terminal:  # a log file: a plain line now and then, no redraws
        yield _log_lines(console, what, total, unit)
        return
    bar = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TaskProgressColumn(),
        RateColumn(unit),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        transient=False,
    )
    task = bar.add_task(what, total=total)

    def advance(done: int, total_now: int | None = None) -> None:
        if total_now is not None:
            bar.update(task, total=total_now)
        bar.update(task, completed=done)

    with bar:
        yield advance


def _log_lines(console: Console, what: str, total: int | None, unit: str) -> Callable[..., None]:
    """``advance`` for a log: a line at each twentieth of the way, every 30 s, and the end."""
    start = time.perf_counter()
    state: dict[str, Any] = {"total": total, "last": start, "step": 0, "base": None}

    def advance(done: int, total_now: int | None = None) -> None:
        if total_now is not None:
            state["total"] = total_now
        if state["base"] is None:  # a resumed run starts part-way: rate from here
            state["base"] = done
        n, now = state["total"], time.perf_counter()
        step = (20 * done // n) if n else 0
        if done != n and step == state["step"] and now - state["last"] < 30:
            return
        state["step"], state["last"] = step, now
        rate = (done - state["base"]) / (now - start) if now > start else 0.0
        left = f", about {(n - done) / rate:.0f} s left" if rate and n else ""
        console.print(f"{what}: {done}/{n or '?'} ({rate:.2f} {unit}/s{left})", highlight=False)

    return advance


@contextmanager
def per_file_bar(
    what: str, *, quiet: bool = False, unit: str = "record"
) -> Iterator[Callable[[str, int, int], None]]:
    """A callable ``advance(source, done, total)``: one bar per source file (a benchmark's
    task files), each with its rate and time left."""
    if quiet:
        yield lambda source, done, total: None
        return
    bar = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        RateColumn(unit),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
    )
    tasks: dict[str, int] = {}

    def advance(source: str, done: int, total: int) -> None:
        if source not in tasks:
            tasks[source] = bar.add_task(f"{what}{source}", total=total)
        bar.update(tasks[source], completed=done, total=total)

    with bar:
        yield advance
