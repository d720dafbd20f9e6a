"""``run_bench``: the episodes in one process or a pool, then the summary."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from ggtp.bench.planning.episode import run_one
from ggtp.bench.planning.metrics import summarize
from ggtp.bench.planning.protocol import BenchError, EpisodeSpec
from ggtp.bench.planning.workers import init_worker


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
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run the episodes (``workers`` processes) and return (the summary JSON, the rows).

    ``llm`` is a client or a spec (``openai:MODEL``, ``replay:FILE`` ...) for the LLM
    methods; ``record`` writes every call to a cassette (one process only, so the cassette
    is written by one writer), which ``--llm replay:FILE`` later re-scores offline.
    """
    t = time.perf_counter()
    out_s = str(out) if out is not None else None
    ck = str(checkpoint) if checkpoint is not None else None
    rows: list[dict[str, Any]] = []
    if record is not None and workers > 1:
        raise BenchError("--record runs in one process: use --workers 1")
    if workers <= 1:
        client = llm
        if isinstance(llm, str):
            from ggtp.llm import client_from_spec

            client = client_from_spec(llm, record=str(record) if record else None)
        try:
            for i, s in enumerate(specs):
                rows.append(run_one(s, out_s, frames, client, ck))
                if progress:
                    progress(i + 1, len(specs))
        finally:
            if client is not None and client is not llm:  # we made it: flush its cassette
                from ggtp.llm import close_client

                close_client(client)
    else:
        if llm is not None and not isinstance(llm, str):
            raise BenchError("with --workers > 1 the LLM is given as a spec string")
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        with ProcessPoolExecutor(
            workers, mp_context=ctx, initializer=init_worker, initargs=(ck,)
        ) as pool:
            futures = [pool.submit(run_one, s, out_s, frames, llm, ck) for s in specs]
            for i, f in enumerate(futures):
                rows.append(f.result())
                if progress:
                    progress(i + 1, len(specs))
    summary = summarize(rows, time.perf_counter() - t, workers)
    summary["checkpoint"] = ck or "bundled context graphormer"
    return summary, rows
