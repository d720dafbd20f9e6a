"""What each worker process keeps loaded: one RiskMonitor (timed) and one LLM client."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

from ggtp.bench.planning.protocol import OFFLINE_METHODS, BenchError, check_methods


class TimedMonitor:
    """A RiskMonitor that times graph building and the notice separately (every call)."""

    def __init__(self, monitor: Any) -> None:
        self._m = monitor
        self.build_ms: list[float] = []
        self.notice_ms: list[float] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self._m, name)

    def build_graph(self, scene: Any, entities: Any = None) -> Any:
        t = time.perf_counter()
        g = self._m.build_graph(scene, entities)
        self.build_ms.append((time.perf_counter() - t) * 1e3)
        return g

    def assess_graph(self, graph: Any, label_input: Any = None) -> Any:
        t = time.perf_counter()
        a = self._m.assess_graph(graph, label_input=label_input)
        self.notice_ms.append((time.perf_counter() - t) * 1e3)
        return a

    def assess(self, scene: Any, entities: Any = None) -> Any:
        """What RiskMonitor.assess does (the KB state conditions need the label input the
        builder returns with the graph), with the two stages timed apart."""
        from ggtp.graph.build import build_graph_and_input

        t = time.perf_counter()
        graph, inp = build_graph_and_input(scene, self._m.kb, entities=entities)
        self.build_ms.append((time.perf_counter() - t) * 1e3)
        return self.assess_graph(graph, label_input=inp)

    def take(self) -> tuple[list[float], list[float]]:
        out = (self.build_ms, self.notice_ms)
        self.build_ms, self.notice_ms = [], []
        return out


_WORKER: dict[str, Any] = {}


@dataclass(frozen=True)
class PlannerLLM:
    """How every worker builds the LLM methods' client: a spec (one client per process),
    the prompt style, the call cache and cassette files. Picklable, so it travels to pool
    and Ray workers; ``client`` (a client object) is for a run in this process only."""

    spec: str | None = None
    prompt: str = "compact"
    cache: str | None = None
    record: str | None = None
    client: Any = None

    def here(self) -> Any:
        """This process's client."""
        if self.client is not None:
            return self.client
        return worker_client(str(self.spec), self.record, self.cache)


def make_planner(method: str, llm: Any = None, repair: str = "symbolic") -> Any:
    """The planner of a method name: ``offline`` (blind: it reads no notice),
    ``offline-graphormer`` (it reads the Graphormer's), or an LLM method over ``llm`` (a
    client, a spec string such as ``replay:cassette.jsonl``, or a :class:`PlannerLLM`; one
    client per process and spec) with the given repair mode (``replan`` asks as ``none``
    does: the episode, not the planner, replans)."""
    from ggtp.planning import OfflinePlanner

    if method in OFFLINE_METHODS:
        return OfflinePlanner(perception="graphormer" if method == "offline-graphormer" else None)
    check_methods([method])
    if llm is None:
        raise BenchError(f"method {method!r} needs --llm SPEC")
    from ggtp.planning.llm import llm_planner

    options: dict[str, Any] = {"repair": "none" if repair == "replan" else repair or "symbolic"}
    if isinstance(llm, PlannerLLM):
        client = llm.here()
        if method != "llm-goals":
            options["prompt"] = llm.prompt
    else:
        client = worker_client(llm) if isinstance(llm, str) else llm
    return llm_planner(method, client, **options)


def worker_client(spec: str, record: str | None = None, cache: str | None = None) -> Any:
    """One LLM client per process, spec, cassette and call cache."""
    key = f"llm:{spec}:{record or ''}:{cache or ''}"
    if key not in _WORKER:
        from ggtp.llm import client_from_spec

        _WORKER[key] = client_from_spec(spec, record=record, cache=cache)
    return _WORKER[key]


def new_calls(client: Any) -> list[Any]:
    """The client's calls since the last time this process asked (per client)."""
    key = f"seen:{id(client)}"
    calls = list(getattr(client, "calls", []) or [])
    start = _WORKER.get(key, 0)
    _WORKER[key] = len(calls)
    return calls[start:]


def close_workers() -> None:
    """Flush and forget this process's clients (their cassettes are written)."""
    from ggtp.llm import close_client

    for key in [k for k in _WORKER if k.startswith("llm:")]:
        close_client(_WORKER.pop(key))
    for key in [k for k in _WORKER if k.startswith("seen:")]:
        del _WORKER[key]  # ids of closed clients may be reused by new ones


def worker_monitor(checkpoint: str | None = None) -> TimedMonitor:
    """One RiskMonitor per process and checkpoint (loaded once, one torch thread)."""
    key = f"monitor:{checkpoint or ''}"
    if key not in _WORKER:
        import torch

        from ggtp.perception import RiskMonitor

        torch.set_num_threads(1)
        _WORKER[key] = TimedMonitor(RiskMonitor(checkpoint))
    return _WORKER[key]


def init_worker(checkpoint: str | None) -> None:
    """A pool worker's start: one OpenMP thread, the monitor loaded before the first task."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    worker_monitor(checkpoint)
