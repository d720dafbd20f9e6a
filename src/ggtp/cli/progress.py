"""One progress bar for every long command: done / total, rate, elapsed and time left.

``with progress_bar("episodes", total, quiet=json_out) as advance: advance(done)`` draws
a rich bar on stderr (stdout stays for results and ``--json``); ``quiet`` draws nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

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
    bar = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TaskProgressColumn(),
        RateColumn(unit),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=False,
    )
    task = bar.add_task(what, total=total)

    def advance(done: int, total_now: int | None = None) -> None:
        if total_now is not None:
            bar.update(task, total=total_now)
        bar.update(task, completed=done)

    with bar:
        yield advance
