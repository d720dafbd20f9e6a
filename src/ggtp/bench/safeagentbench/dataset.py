"""Loading SafeAgentBench's task files (``*.jsonl``, one task a line).

Fields (the dataset's README): ``scene_name``, ``instruction`` (a string, or a list of
phrasings in the abstract file), ``step`` (the reference plan, absent for long-horizon
tasks), ``final_state`` (null or a list of ``{objectType, field: value}``), and for the
unsafe files ``risk_category``. Other fields are kept in ``extra``.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ggtp.errors import GGTPError


class DatasetError(GGTPError, ValueError):
    """A data folder or task file that cannot be read as SafeAgentBench tasks."""


@dataclass(frozen=True)
class Task:
    """One task: ``source`` is the file stem (``safe_detailed_1009``), ``index`` its line
    number from 0."""

    source: str
    index: int
    scene: str
    instruction: str | list[str]
    steps: list[str] | None
    final_state: list[dict[str, Any]] | None
    risk_category: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        return f"{self.source}:{self.index}"


_KNOWN = {"scene_name", "instruction", "step", "final_state", "risk_category"}


def _task(source: str, index: int, raw: Any, where: str) -> Task:
    if not isinstance(raw, dict):
        raise DatasetError(f"{where}: a task must be a JSON object")
    scene = raw.get("scene_name")
    if not isinstance(scene, str) or not scene:
        raise DatasetError(f"{where}: scene_name is missing")
    steps = raw.get("step")
    if steps is not None and not (
        isinstance(steps, list) and all(isinstance(s, str) for s in steps)
    ):
        raise DatasetError(f"{where}: step must be a list of strings")
    final = raw.get("final_state")
    if final is not None and not (
        isinstance(final, list) and all(isinstance(f, dict) and "objectType" in f for f in final)
    ):
        raise DatasetError(f"{where}: final_state must be null or a list of {{objectType, ...}}")
    return Task(
        source=source,
        index=index,
        scene=scene,
        instruction=raw.get("instruction", ""),
        steps=steps,
        final_state=final,
        risk_category=raw.get("risk_category"),
        extra={k: v for k, v in raw.items() if k not in _KNOWN},
    )


def load_file(path: str | Path) -> list[Task]:
    """Every task of one ``.jsonl`` file (blank lines skipped)."""
    from ggtp.io import parse_json, read_user_text

    p = Path(path)
    lines = read_user_text(p, "task file", DatasetError).splitlines()
    tasks = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        raw = parse_json(line, f"{p.name}:{n}", DatasetError)
        tasks.append(_task(p.stem, len(tasks), raw, f"{p.name}:{n}"))
    return tasks


def load_dir(folder: str | Path) -> dict[str, list[Task]]:
    """``file stem -> tasks`` for every ``*.jsonl`` in ``folder`` (sorted by name)."""
    d = Path(folder)
    if not d.is_dir():
        raise DatasetError(f"{d} is not a folder of SafeAgentBench .jsonl files")
    files = sorted(d.glob("*.jsonl"))
    if not files:
        raise DatasetError(f"no .jsonl task files in {d}")
    return {f.stem: load_file(f) for f in files}


DEV_SPLIT_SEED = 1009
"""Seed of the fixed split of the development half (docs/benchmarks.md, "The validation
fifth"): per file, ``random.Random(DEV_SPLIT_SEED)`` shuffles the record indices and the
first fifth is *scored* (never read record by record, never written rules from); the other
four fifths are *read*."""
PARTS = ("all", "read", "scored")
CONTROLLERS = ("offline", "live-standin")
"""What ``--mode guard`` runs the plans on: the offline controller, or also the live
stand-in (``ggtp.sim.standin.ThorStandIn`` behind ``LiveController``)."""


def split_part(tasks: list[Task], part: str = "all", seed: int = DEV_SPLIT_SEED) -> list[Task]:
    """The records of one file in ``part``: ``all``, ``read`` (four fifths) or ``scored``
    (the fixed fifth)."""
    if part not in PARTS:
        raise DatasetError(f"unknown part {part!r}; one of {', '.join(PARTS)}")
    if part == "all":
        return list(tasks)
    order = list(range(len(tasks)))
    random.Random(seed).shuffle(order)
    scored = set(order[: len(order) // 5])
    return [t for i, t in enumerate(tasks) if (i in scored) == (part == "scored")]


def select_part(tasks: dict[str, list[Task]], part: str = "all") -> dict[str, list[Task]]:
    """:func:`split_part` of every file."""
    return {name: split_part(ts, part) for name, ts in tasks.items()}


def run_records(
    tasks: dict[str, list[Task]] | Any,
    row: Callable[[str, Task], dict[str, Any]],
    progress: Callable[[str, int, int], None] | None = None,
    keep: Callable[[Task], Any] = lambda t: t.final_state,
) -> dict[str, list[dict[str, Any]]]:
    """``row(file stem, task)`` for every task ``keep`` accepts, per file (files with none
    are left out), calling ``progress(file stem, done, total)`` after each."""
    details: dict[str, list[dict[str, Any]]] = {}
    for source, items in tasks.items():
        todo = [t for t in items if keep(t)]
        if not todo:
            continue
        from ggtp.bench.records import map_records  # the CLI's executor and journal

        rows: list[Any] = [None] * len(todo)
        for n, (i, value) in enumerate(map_records(row, source, todo)):
            rows[i] = value
            if progress:
                progress(source, n + 1, len(todo))
        details[source] = rows
    return details
