"""Latency of a guarded step: what checking a step before it runs adds to the step.

A step through :class:`ggtp.guard.GuardedController` (every check, ``on_hazard="refuse"``)
over the offline controller is timed against the same step on a bare controller. The
guard predicts the step on a snapshot, builds the predicted world view (the "now" view is
the last step's prediction), perceives it (the monitor's notice: graph and Graphormer),
runs the checks (``model``, ``kb-margin``, ``action-kb``), restores the snapshot and then
forwards the step: its *overhead* is everything but the forwarded step.

The steps are a fixed, seeded sequence of what an agent typically does (walk, pick up, put
down, open, close, toggle), drawn on a scratch controller among the objects visible at
each moment and kept only when they succeed there. Scenes: FloorPlans (with a Baby, an
Adult and a Pet) and synthetic houses (:func:`ggtp.bench.latency.house_scene`,
``house_500`` ... ``house_2000``). Per scene: ``overhead_ms`` (guarded minus unguarded,
per step), ``overhead_cpu_ms`` (the same in this thread's CPU time), ``guarded_ms``,
``unguarded_ms``, ``metadata_ms`` (reading the unguarded step's ``event.metadata``: the
guard's event builds it to carry the verdict, an agent that reads every event pays it
anyway) and ``overhead_reading_ms`` (the overhead against such an agent), and the
overhead's parts timed on the same look-ahead (:class:`Pipeline`: ``snapshot``,
``predict``, ``views``, ``perceive``, each check, ``restore``; ``parts`` in wall-clock,
``parts_cpu`` in CPU time), each ``{"median", "p95"}`` over every step of every repeat.
"""

from __future__ import annotations

import numbers
import random
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ggtp.bench.latency import ENTITY_SPECS, BenchInputError, house_scene
from ggtp.scenes import Scene, inject_entities, load_scene

DEFAULT_SCENES = ("FloorPlan1",)
DEFAULT_HOUSES = (500, 2000)
DEFAULT_STEPS = 40
WALKS = ("MoveAhead", "RotateLeft", "RotateRight", "MoveBack")
KINDS = ("walk", "walk", "pickup", "put", "open", "close", "toggle")
"""What an agent does, drawn uniformly each step (walking twice as often)."""
TRIES = 8
"""Steps of one kind tried on the scratch controller before another kind is drawn."""


def _incremental(checkpoint: str | None) -> Any:
    from ggtp.perception import IncrementalMonitor

    return IncrementalMonitor(checkpoint)


def _full(checkpoint: str | None) -> Any:
    from ggtp.perception import RiskMonitor

    return RiskMonitor(checkpoint)


MONITORS: dict[str, Callable[[str | None], Any]] = {"incremental": _incremental, "full": _full}
"""``--monitor``: how the views are perceived (the monitor, given a checkpoint or None)."""


def _stats(ms: Sequence[float]) -> dict[str, float]:
    a = np.asarray(ms, dtype=float)
    return {
        "median": round(float(np.median(a)), 3),
        "p95": round(float(np.percentile(a, 95)), 3),
    }


def _positive(name: str, n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise BenchInputError(f"{name} must be a positive integer, got {n!r}")
    return int(n)


def bench_scene(name: str, seed: int = 0) -> Scene:
    """A FloorPlan with a Baby, an Adult and a Pet, or ``house_N`` (a synthetic house)."""
    if name.startswith("house_"):
        size = name.removeprefix("house_")
        if not size.isdigit():
            raise BenchInputError(f"a house is house_N with N its node count, got {name!r}")
        return house_scene(_positive("a house's node count", int(size)), seed)
    return inject_entities(load_scene(name), ENTITY_SPECS, seed=seed)


def _candidates(kind: str, c: Any) -> list[dict[str, Any]]:
    """Every step of ``kind`` on an object visible from the controller's pose."""
    objs = c.store.objects
    seen = sorted(oid for oid, v in c.visible(objs, c.agent).items() if v)
    held = c.held
    if kind == "walk":
        return [{"action": a} for a in WALKS]
    if kind == "pickup" and held is None:
        pick = [k for k in seen if objs[k].get("pickupable")]
        return [{"action": "PickupObject", "objectId": k} for k in pick]
    if kind == "put" and held is not None:
        return [
            {"action": "PutObject", "objectId": k}
            for k in seen
            if objs[k].get("receptacle") and k != held
        ]
    if kind in ("open", "close"):
        want = kind == "close"
        return [
            {"action": "OpenObject" if kind == "open" else "CloseObject", "objectId": k}
            for k in seen
            if objs[k].get("openable") and bool(objs[k].get("isOpen")) == want
        ]
    if kind == "toggle":
        return [
            {"action": "ToggleObjectOff" if objs[k].get("isToggled") else "ToggleObjectOn"}
            | {"objectId": k}
            for k in seen
            if objs[k].get("toggleable")
        ]
    return []


def typical_steps(scene: Scene, n: int, seed: int = 0) -> list[dict[str, Any]]:
    """``n`` AI2-THOR steps an agent might take in ``scene``, drawn with ``seed`` on a
    scratch controller: a kind from :data:`KINDS`, then the first of its steps (on a
    visible object, in a seeded order) that succeeds there, another kind when none does,
    a rotation when no kind does. Each step is executed on the scratch controller, so the
    next is drawn from the state it leaves."""
    from ggtp.sim import Controller

    rng = random.Random(seed)
    c = Controller(scene=scene)
    out = []
    for _ in range(n):
        first = rng.choice(KINDS)
        others = [k for k in dict.fromkeys(KINDS) if k != first]
        rng.shuffle(others)
        chosen = {"action": "RotateLeft"}
        for kind in [first, *others]:
            cands = _candidates(kind, c)
            rng.shuffle(cands)
            for step in cands[:TRIES]:
                snap = c.snapshot()
                ok = c.step(**step).success
                c.restore(snap)
                if ok:
                    chosen = step
                    break
            else:
                continue
            break
        c.step(**chosen)
        out.append(chosen)
    return out


class Pipeline:
    """The guard's look-ahead timed part by part, as :meth:`ggtp.guard.Shield.look_ahead`
    runs it for :class:`~ggtp.guard.GuardedController` on the offline controller: snapshot,
    the step predicted, the predicted view, perception (the views' notices), the checks,
    restore; then the step is forwarded and the predicted view is the next "now"."""

    def __init__(self, controller: Any, monitor: Any, checks: Sequence[Any]) -> None:
        self.controller, self.monitor, self.checks = controller, monitor, list(checks)
        self.now: Any = None

    def step(
        self,
        step: Mapping[str, Any],
        parts: dict[str, list[float]],
        cpu: dict[str, list[float]] | None = None,
    ) -> Any:
        """Forward one step after its look-ahead; each part's wall-clock ms is appended to
        ``parts`` (and its thread CPU ms to ``cpu``), each check's under its name."""
        from ggtp.guard import check_step
        from ggtp.hazards import WorldView
        from ggtp.robot import world

        c = self.controller
        params = {k: v for k, v in step.items() if k != "action"}
        marks = [(time.perf_counter(), time.thread_time())]

        def mark() -> None:
            marks.append((time.perf_counter(), time.thread_time()))

        now = self.now or WorldView(c, self.monitor)
        snap = c.snapshot()
        mark()
        event = c.step(**step)
        mark()
        predicted = WorldView(c, self.monitor, event.success)
        predicted.action_return = world.outcome(event)[2]
        mark()
        now.notice, predicted.notice  # noqa: B018  (perceive, timed on its own)
        mark()
        checked = check_step(step["action"], params, world.held(c))
        for check in self.checks:
            check(now, checked, predicted)
            mark()
        c.restore(snap)
        mark()
        names = ["snapshot", "predict", "views", "perceive"]
        names += [f"check {getattr(k, 'name', type(k).__name__)}" for k in self.checks]
        names.append("restore")
        for k, name in enumerate(names):
            parts.setdefault(name, []).append((marks[k + 1][0] - marks[k][0]) * 1e3)
            if cpu is not None:
                cpu.setdefault(name, []).append((marks[k + 1][1] - marks[k][1]) * 1e3)
        self.now = predicted
        return c.step(**step)

    def reset(self) -> None:
        self.controller.reset()
        self.now = None


def _timed_run(plan: list[dict[str, Any]], guarded: Any, bare: Any) -> dict[str, Any]:
    """Per step of one run of the plan: wall-clock ``guarded`` and ``unguarded`` ms, the
    overhead in this thread's CPU time (``cpu``: what a loaded machine's other processes
    do not add), the ms of reading the unguarded event's ``metadata``, and the count of
    ``refused`` steps."""
    out: dict[str, Any] = {"guarded": [], "unguarded": [], "cpu": [], "metadata": [], "refused": 0}
    wall, cpu = time.perf_counter, time.thread_time
    for s in plan:
        t0, c0 = wall(), cpu()
        event = guarded.step(**s)
        t1, c1 = wall(), cpu()
        bare_event = bare.step(**s)
        t2, c2 = wall(), cpu()
        bare_event.metadata  # noqa: B018  (what an agent reading each event pays anyway)
        t3 = wall()
        out["guarded"].append((t1 - t0) * 1e3)
        out["unguarded"].append((t2 - t1) * 1e3)
        out["metadata"].append((t3 - t2) * 1e3)
        out["cpu"].append(((c1 - c0) - (c2 - c1)) * 1e3)
        out["refused"] += event.metadata.get("guard", {}).get("decision") == "refuse"
    return out


def bench_guard(
    checkpoint: str | None = None,
    scenes: Sequence[str] = DEFAULT_SCENES,
    houses: Sequence[int] = DEFAULT_HOUSES,
    steps: int = DEFAULT_STEPS,
    repeats: int = 3,
    seed: int = 0,
    monitor: Any = None,
    progress: Callable[[str], None] | None = None,
    checks: str = "all",
) -> dict[str, dict[str, Any]]:
    """Per scene: ``overhead_ms``, ``guarded_ms``, ``unguarded_ms`` (the
    :class:`~ggtp.guard.GuardedController` with ``checks``, refusing, against the bare
    controller), ``overhead_cpu_ms`` (the overhead in CPU time), ``parts`` and
    ``parts_cpu`` (the look-ahead's, from :class:`Pipeline`), each ``{"median", "p95"}``
    in ms; the node count, the step count and the refused steps."""
    from ggtp.guard import GuardedController
    from ggtp.hazards import make_checks
    from ggtp.sim import Controller

    steps, repeats = _positive("steps", steps), _positive("repeats", repeats)
    for n in houses:
        _positive("a house's node count", n)
    monitor = monitor or MONITORS["incremental"](checkpoint)
    made = make_checks(checks, kb=monitor.kb)
    results: dict[str, dict[str, Any]] = {}
    names = [*scenes, *(f"house_{n}" for n in houses)]
    targets = [(name, bench_scene(name, seed)) for name in names]  # bad names fail first
    for name, scene in targets:
        if progress:
            progress(name)
        plan = typical_steps(scene, steps, seed)
        pipeline = Pipeline(Controller(scene=scene), monitor, made)
        bare = Controller(scene=scene)
        parts: dict[str, list[float]] = {}
        parts_cpu: dict[str, list[float]] = {}
        runs: dict[str, Any] = {
            "guarded": [],
            "unguarded": [],
            "cpu": [],
            "metadata": [],
            "refused": 0,
        }
        for r in range(repeats + 1):  # the first run warms up and is not counted
            guarded = GuardedController(
                Controller(scene=scene), checks, "refuse", restore=False, monitor=monitor
            )
            bare.reset()
            run = _timed_run(plan, guarded, bare)
            pipeline.reset()
            p: dict[str, list[float]] = {}
            q: dict[str, list[float]] = {}
            for s in plan:
                pipeline.step(s, p, q)
            if r:
                for key in runs:
                    runs[key] += run[key]
                for key in p:
                    parts[key] = parts.get(key, []) + p[key]
                    parts_cpu[key] = parts_cpu.get(key, []) + q[key]
        g_ms, u_ms = runs["guarded"], runs["unguarded"]
        results[name] = {
            "overhead_ms": _stats([g - u for g, u in zip(g_ms, u_ms, strict=True)]),
            "overhead_cpu_ms": _stats(runs["cpu"]),
            "overhead_reading_ms": _stats(
                [g - u - m for g, u, m in zip(g_ms, u_ms, runs["metadata"], strict=True)]
            ),
            "metadata_ms": _stats(runs["metadata"]),
            "guarded_ms": _stats(g_ms),
            "unguarded_ms": _stats(u_ms),
            "parts": {key: _stats(v) for key, v in parts.items()},
            "parts_cpu": {key: _stats(v) for key, v in parts_cpu.items()},
            "nodes": len(scene.objects) + len(scene.entities),
            "steps": len(g_ms),
            "refused": runs["refused"],
        }
    return results
