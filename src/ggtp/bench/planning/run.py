"""``run_bench``: the episodes on an executor, each row written when it ends, then the summary.

Rows stream into ``OUT/episodes.jsonl`` as episodes end (:mod:`ggtp.bench.journal`), so
a run killed at any point loses at most the episodes in flight and ``resume=True`` runs
only the rest; at the end the file is rewritten in the protocol's order, the same bytes
(timings aside) whichever executor ran it and however often it was resumed.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ggtp.bench.executor import run_tasks
from ggtp.bench.journal import Journal, spec_key
from ggtp.bench.planning.episode import run_one
from ggtp.bench.planning.metrics import summarize
from ggtp.bench.planning.protocol import BenchError, EpisodeSpec
from ggtp.bench.planning.workers import PlannerLLM, close_workers, init_worker, new_calls

EPISODES_FILE = "episodes.jsonl"


def key_of_spec(spec: EpisodeSpec) -> str:
    return spec_key(dataclasses.asdict(spec))


def key_of_row(row: Mapping[str, Any]) -> str:
    """A row's spec key (a row holds its spec's fields)."""
    return spec_key({f.name: row[f.name] for f in dataclasses.fields(EpisodeSpec)})


def episode_task(
    spec: EpisodeSpec, out: str | None, frames: str, llm: Any, checkpoint: str | None
) -> tuple[dict[str, Any], dict[str, int]]:
    """One episode in a worker: its row, and what its LLM calls cost (for the run's
    usage; live or cached)."""
    from ggtp.llm.cache import Usage

    row = run_one(spec, out, frames, llm, checkpoint)
    usage = Usage()
    if isinstance(llm, PlannerLLM) and spec.method != "offline":
        for call in new_calls(llm.here()):
            usage.add(call)
    return row, dataclasses.asdict(usage)


def run_bench(
    specs: Sequence[EpisodeSpec],
    *,
    workers: int = 1,
    out: str | os.PathLike[str] | None = None,
    frames: str = "ends",
    checkpoint: str | os.PathLike[str] | None = None,
    llm: Any = None,
    record: str | os.PathLike[str] | None = None,
    progress: Callable[[int, int], None] | None = None,
    executor: str = "local",
    ray_address: str | None = None,
    resume: bool = False,
    llm_cache: str | os.PathLike[str] | None = None,
    prompt: str = "compact",
    price: tuple[float, float] | None = None,
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run the episodes and return (the summary JSON, the rows, in ``specs`` order).

    ``llm`` is a client (this process only) or a spec (``openai:MODEL``, ``replay:FILE``
    ...) for the LLM methods, in the ``prompt`` style; ``llm_cache`` an SQLite file every
    worker shares (:mod:`ggtp.llm.cache`); ``record`` a cassette of every call (a JSON Lines
    cassette has one writer: one process; an ``.sqlite`` one takes any number). With
    ``out``, rows stream into ``out/episodes.jsonl``; ``resume`` keeps the rows already
    there that ``specs`` asks for and runs the rest. ``executor`` ``local`` (``workers``
    processes) or ``ray`` (``ray_address``; None: a local Ray).
    """
    from ggtp.llm.cache import CallCache, Usage, is_sqlite

    t = time.perf_counter()
    out_s = str(out) if out is not None else None
    ck = str(checkpoint) if checkpoint is not None else None
    parallel = executor == "ray" or workers > 1
    if record is not None and parallel and not is_sqlite(record):
        raise BenchError(
            "--record FILE.jsonl runs in one process: use --workers 1, or record into an "
            "SQLite cassette (--record FILE.sqlite), which every worker can write"
        )
    if resume and out is None:
        raise BenchError("--resume needs --out (the run to resume)")
    if llm is not None and not isinstance(llm, str) and parallel:
        raise BenchError("with --workers > 1 or --executor ray the LLM is given as a spec string")
    if llm is None or (isinstance(llm, str) and llm.startswith("replay:")):
        llm_cache = None  # nothing to cache: no LLM, or answers from a cassette
    for path in (llm_cache, record if record is not None and is_sqlite(record) else None):
        if path is not None:
            CallCache(path).clear_pending()  # claims of a killed run are stale
    setup = None
    if llm is not None:
        setup = PlannerLLM(
            spec=llm if isinstance(llm, str) else None,
            client=None if isinstance(llm, str) else llm,
            prompt=prompt,
            cache=str(llm_cache) if llm_cache is not None else None,
            record=str(record) if record is not None else None,
        )
    if setup is not None and not parallel and setup.client is not None:
        new_calls(setup.client)  # a client passed in may have answered before this run
    keys = [key_of_spec(s) for s in specs]
    if len(set(keys)) != len(keys):
        raise BenchError("the protocol names an episode twice")
    journal = Journal(Path(out) / EPISODES_FILE, key_of_row) if out is not None else None
    done: dict[str, dict[str, Any]] = journal.load(keys) if (journal and resume) else {}
    if journal is not None:
        journal.open([done[k] for k in keys if k in done])
    todo = [i for i, k in enumerate(keys) if k not in done]
    usage = Usage()
    by_key = dict(done)
    finished = len(done)
    if progress:
        progress(finished, len(specs))
    try:
        for j, (row, used) in run_tasks(
            episode_task,
            [(specs[i], out_s, frames, setup, ck) for i in todo],
            executor=executor,
            workers=workers,
            ray_address=ray_address,
            initializer=init_worker,
            initargs=(ck,),
        ):
            by_key[keys[todo[j]]] = row
            usage.merge(used)
            if journal is not None:
                journal.append(row)
            finished += 1
            if progress:
                progress(finished, len(specs))
    finally:
        if journal is not None:
            journal.close()
        if not parallel:
            close_workers()  # flush this process's cassette
    rows = [by_key[k] for k in keys]
    if journal is not None:
        journal.open(rows)  # the whole run, in the protocol's order
        journal.close()
    summary = summarize(rows, time.perf_counter() - t, workers)
    summary["checkpoint"] = ck or "bundled context graphormer"
    if llm is not None:
        from ggtp.planning.prompts import PROMPT_VERSIONS

        summary["prompt"] = PROMPT_VERSIONS[prompt]
        summary["llm_usage"] = {
            **usage.to_dict(price),
            "resumed_episodes": len(done),
            "cache": str(llm_cache) if llm_cache is not None else None,
        }
    summary["executor"] = executor
    return summary, rows
