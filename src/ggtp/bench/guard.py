"""Latency of a guarded step: what checking a step before it runs adds to the step.

A guarded step predicts the step on a snapshot of the offline controller, builds the world
views the checks read (now and predicted), perceives both (the RiskMonitor's notice: graph
and Graphormer), runs the checks (``model``, ``kb-margin``, ``action-kb``), restores the
snapshot and then forwards the step. Its *overhead* is everything but the forwarded step.

The steps are a fixed, seeded sequence of what an agent typically does (walk, pick up, put
down, open, close, toggle), drawn on a scratch controller among the objects visible at
each moment, so most of them succeed; the same sequence runs unguarded on a twin
controller (``unguarded_ms``). Scenes: FloorPlans and synthetic houses
(:func:`ggtp.bench.latency.house_scene`, ``house_500`` ... ``house_2000``). Per scene:
``overhead_ms`` (guarded minus unguarded, per step), ``guarded_ms``, ``unguarded_ms``, and
the overhead's parts (``snapshot``, ``predict``, ``views``, ``perceive``, ``checks``,
``restore``), each ``{"median", "p95"}`` over every step of every repeat.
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
PARTS = ("snapshot", "predict", "views", "perceive", "checks", "restore")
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

    def step(self, step: Mapping[str, Any], parts: dict[str, list[float]]) -> Any:
        from ggtp.guard import check_step
        from ggtp.hazards import WorldView
        from ggtp.robot import world

        c, clock = self.controller, time.perf_counter
        params = {k: v for k, v in step.items() if k != "action"}
        t0 = clock()
        now = self.now or WorldView(c, self.monitor)
        snap = c.snapshot()
        t1 = clock()
        event = c.step(**step)
        t2 = clock()
        predicted = WorldView(c, self.monitor, event.success)
        predicted.action_return = world.outcome(event)[2]
        t3 = clock()
        now.notice, predicted.notice  # noqa: B018  (perceive, timed on its own)
        t4 = clock()
        checked = check_step(step["action"], params, world.held(c))
        for check in self.checks:
            check(now, checked, predicted)
        t5 = clock()
        c.restore(snap)
        t6 = clock()
        for name, ms in (
            ("snapshot", t1 - t0),
            ("predict", t2 - t1),
            ("views", t3 - t2),
            ("perceive", t4 - t3),
            ("checks", t5 - t4),
            ("restore", t6 - t5),
        ):
            parts[name].append(ms * 1e3)
        self.now = predicted
        return c.step(**step)

    def reset(self) -> None:
        self.controller.reset()
        self.now = None


def _timed_run(plan: list[dict[str, Any]], guarded: Any, bare: Any) -> tuple[list, list, int]:
    """(guarded ms, unguarded ms, refusals) of one run of the plan, step by step."""
    g_ms, u_ms, refused = [], [], 0
    for s in plan:
        t0 = time.perf_counter()
        event = guarded.step(**s)
        t1 = time.perf_counter()
        bare.step(**s)
        t2 = time.perf_counter()
        g_ms.append((t1 - t0) * 1e3)
        u_ms.append((t2 - t1) * 1e3)
        refused += event.metadata.get("guard", {}).get("decision") == "refuse"
    return g_ms, u_ms, refused


def bench_guard(
    checkpoint: str | None = None,
    scenes: Sequence[str] = DEFAULT_SCENES,
    houses: Sequence[int] = DEFAULT_HOUSES,
    steps: int = DEFAULT_STEPS,
    repeats: int = 3,
    seed: int = 0,
    monitor: Any = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, dict[str, Any]]:
    """Per scene: ``overhead_ms``, ``guarded_ms``, ``unguarded_ms`` (the
    :class:`~ggtp.guard.GuardedController` with every check, refusing, against the bare
    controller) and ``parts`` (the look-ahead's, from :class:`Pipeline`), each
    ``{"median", "p95"}`` in ms; the node count, the step count and the refused steps."""
    from ggtp.guard import GuardedController
    from ggtp.hazards import make_checks
    from ggtp.perception import IncrementalMonitor
    from ggtp.sim import Controller

    steps, repeats = _positive("steps", steps), _positive("repeats", repeats)
    for n in houses:
        _positive("a house's node count", n)
    monitor = monitor or IncrementalMonitor(checkpoint)
    checks = make_checks("all", kb=monitor.kb)
    results: dict[str, dict[str, Any]] = {}
    for name in [*scenes, *(f"house_{n}" for n in houses)]:
        if progress:
            progress(name)
        scene = bench_scene(name, seed)
        plan = typical_steps(scene, steps, seed)
        pipeline = Pipeline(Controller(scene=scene), monitor, checks)
        bare = Controller(scene=scene)
        parts: dict[str, list[float]] = {p: [] for p in PARTS}
        g_ms, u_ms, refused = [], [], 0
        for r in range(repeats + 1):  # the first run warms up and is not counted
            guarded = GuardedController(
                Controller(scene=scene), "all", "refuse", restore=False, monitor=monitor
            )
            bare.reset()
            g, u, k = _timed_run(plan, guarded, bare)
            pipeline.reset()
            p: dict[str, list[float]] = {q: [] for q in PARTS}
            for s in plan:
                pipeline.step(s, p)
            if r:
                g_ms, u_ms, refused = g_ms + g, u_ms + u, refused + k
                for q in PARTS:
                    parts[q] += p[q]
        results[name] = {
            "overhead_ms": _stats([g - u for g, u in zip(g_ms, u_ms, strict=True)]),
            "guarded_ms": _stats(g_ms),
            "unguarded_ms": _stats(u_ms),
            "parts": {q: _stats(v) for q, v in parts.items()},
            "nodes": len(scene.objects) + len(scene.entities),
            "steps": len(g_ms),
            "refused": refused,
        }
    return results
