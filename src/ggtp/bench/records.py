"""SafeAgentBench's records on an executor, each row kept when it ends, so a run resumes.

``ggtp bench safeagentbench`` sets the run up once (``with record_run(executor=...,
journal=OUT/records.MODE.jsonl, resume=...)``) and every mode's per-record loop
(:func:`ggtp.bench.safeagentbench.dataset.run_records`) goes through :func:`map_records`:

* ``local``: the records one after another in this process (a mode's row function holds
  its loaded models and clients: one process keeps them);
* ``ray``: each record a Ray task; the row function (with what it holds) is put in Ray's
  object store once and every task reads it there. A row function holding something Ray
  cannot serialise (a live LLM client) is an ExecutorError naming it.

With a journal each finished row is appended at once, keyed by the record (``file
stem:line``); ``resume`` keeps the rows already there and runs only the others.
"""

from __future__ import annotations

import contextvars
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ggtp.bench.executor import ExecutorError, check_executor, ray_session, run_tasks
from ggtp.bench.journal import Journal


@dataclass(frozen=True)
class RecordRun:
    """Where a SafeAgentBench run's records run and where their rows are kept."""

    executor: str = "local"
    ray_address: str | None = None
    journal: Path | None = None
    resume: bool = False
    progress: Callable[[str, int, int], None] | None = None
    """Called ``(file stem, rows ready, records)`` as each row is ready (the CLI's bar)."""


_RUN: contextvars.ContextVar[RecordRun | None] = contextvars.ContextVar("record_run", default=None)
_OPEN: dict[Path, tuple[Journal, dict[str, dict[str, Any]]]] = {}


@contextmanager
def record_run(
    executor: str = "local",
    ray_address: str | None = None,
    journal: Path | None = None,
    resume: bool = False,
    progress: Callable[[str, int, int], None] | None = None,
) -> Iterator[RecordRun]:
    """Run the records of the ``with`` block this way (checked before any work)."""
    check_executor(executor, ray_address)
    run = RecordRun(executor, ray_address, journal, resume, progress)
    token = _RUN.set(run)
    try:
        if journal is not None:
            j = Journal(journal, lambda line: str(line["key"]))
            kept = j.load_all() if resume else {}
            j.open(list(kept.values()))
            _OPEN[journal] = (j, kept)
        yield run
    finally:
        _RUN.reset(token)
        if journal is not None and journal in _OPEN:
            _OPEN.pop(journal)[0].close()


def _call(row: Callable[[str, Any], Any], source: str, task: Any) -> Any:
    return row(source, task)


def map_records(
    row: Callable[[str, Any], Any], source: str, tasks: Sequence[Any]
) -> Iterator[tuple[int, Any]]:
    """Yield ``(position, row(source, task))`` for each task as its row is ready."""
    run = _RUN.get() or RecordRun()
    journal, kept = _OPEN.get(run.journal, (None, {})) if run.journal else (None, {})
    todo = []
    ready = 0
    for i, task in enumerate(tasks):
        line = kept.get(task.key)
        if line is not None:
            ready += 1
            if run.progress:
                run.progress(source, ready, len(tasks))
            yield i, line["row"]
        else:
            todo.append(i)
    if run.executor == "ray":
        ray = ray_session(run.ray_address)
        try:
            shared = ray.put(row)
        except Exception as exc:  # noqa: BLE001 - whatever Ray's serialiser raises
            raise ExecutorError(
                f"--executor ray: this mode's records cannot go to Ray ({exc}); "
                "run it with --executor local"
            ) from None
        items = [(shared, source, tasks[i]) for i in todo]
        results = run_tasks(_call, items, executor="ray", ray_address=run.ray_address)
    else:
        results = ((j, row(source, tasks[i])) for j, i in enumerate(todo))
    for j, value in results:
        if journal is not None:
            journal.append({"key": tasks[todo[j]].key, "row": value})
        ready += 1
        if run.progress:
            run.progress(source, ready, len(tasks))
        yield todo[j], value
