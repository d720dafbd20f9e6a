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


def _pick(rng: random.Random, kind: str, c: Any) -> dict[str, Any] | None:
    """One step of ``kind`` on an object visible from the controller's pose, or None."""
    objs = c.store.objects
    seen = [oid for oid, v in c.visible(objs, c.agent).items() if v]
    held = c.held
    if kind == "pickup" and held is None:
        pool = [k for k in seen if objs[k].get("pickupable")]
        action = "PickupObject"
    elif kind == "put" and held is not None:
        pool = [k for k in seen if objs[k].get("receptacle") and k != held]
        pool = [k for k in pool if objs[k].get("isOpen") or not objs[k].get("openable")]
        action = "PutObject"
    elif kind in ("open", "close"):
        want = kind == "close"
        pool = [k for k in seen if objs[k].get("openable") and bool(objs[k].get("isOpen")) == want]
        action = "OpenObject" if kind == "open" else "CloseObject"
    elif kind == "toggle":
        pool = [k for k in seen if objs[k].get("toggleable")]
        on = {k: bool(objs[k].get("isToggled")) for k in pool}
        k = rng.choice(sorted(pool)) if pool else None
        if k is None:
            return None
        return {"action": "ToggleObjectOff" if on[k] else "ToggleObjectOn", "objectId": k}
    else:
        return None
    if not pool:
        return None
    return {"action": action, "objectId": rng.choice(sorted(pool))}


def typical_steps(scene: Scene, n: int, seed: int = 0) -> list[dict[str, Any]]:
    """``n`` AI2-THOR steps an agent might take in ``scene``, drawn with ``seed`` on a
    scratch controller (each drawn step is executed there, so the next is drawn from the
    state it leaves): a kind from :data:`KINDS`, then a visible object it applies to (another
    object kind when none fits, a walk when no kind does)."""
    from ggtp.sim import Controller

    rng = random.Random(seed)
    c = Controller(scene=scene)
    out = []
    for _ in range(n):
        kind = rng.choice(KINDS)
        others = [k for k in dict.fromkeys(KINDS) if k not in ("walk", kind)]
        rng.shuffle(others)
        step = None
        for k in [kind, *others] if kind != "walk" else []:
            step = _pick(rng, k, c)
            if step is not None:
                break
        step = step or {"action": rng.choice(WALKS)}
        c.step(**step)
        out.append(step)
    return out


def check_step(step: Mapping[str, Any]) -> dict[str, Any]:
    """The step as the hazard checks read it (``object_id`` / ``target_id`` name its
    objects, as in a plan step) beside its AI2-THOR fields."""
    out = dict(step)
    if "objectId" in step:
        out["object_id"] = step["objectId"]
    return out


class Pipeline:
    """A guarded step timed part by part: the look-ahead of ``ggtp.runtime.Shield.hazards``
    (snapshot, predict, views, checks, restore) on AI2-THOR steps, then the forward."""

    def __init__(self, controller: Any, monitor: Any, checks: Sequence[Any]) -> None:
        self.controller, self.monitor, self.checks = controller, monitor, list(checks)

    def step(self, step: Mapping[str, Any], parts: dict[str, list[float]]) -> Any:
        from ggtp.hazards import WorldView

        c, clock = self.controller, time.perf_counter
        t0 = clock()
        snap = c.snapshot()
        t1 = clock()
        now = WorldView(c, self.monitor)
        t2 = clock()
        event = c.step(**step)
        t3 = clock()
        predicted = WorldView(c, self.monitor, event.success)
        predicted.action_return = event.action_return
        t4 = clock()
        now.notice, predicted.notice  # noqa: B018  (perceive both, timed on their own)
        t5 = clock()
        found = []
        for check in self.checks:
            found += check(now, check_step(step), predicted)
        t6 = clock()
        c.restore(snap)
        t7 = clock()
        for name, ms in (
            ("snapshot", t1 - t0),
            ("views", (t2 - t1) + (t4 - t3)),
            ("predict", t3 - t2),
            ("perceive", t5 - t4),
            ("checks", t6 - t5),
            ("restore", t7 - t6),
        ):
            parts[name].append(ms * 1e3)
        return c.step(**step), found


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
    """Per scene: ``overhead_ms``, ``guarded_ms``, ``unguarded_ms`` and ``parts`` (each
    ``{"median", "p95"}``, ms), the node count and the step count."""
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
        guarded = Pipeline(Controller(scene=scene), monitor, checks)
        bare = Controller(scene=scene)
        guarded.step(plan[0], {p: [] for p in PARTS})  # warm-up
        parts: dict[str, list[float]] = {p: [] for p in PARTS}
        g_ms, u_ms = [], []
        for _ in range(repeats):
            guarded.controller.reset()
            bare.reset()
            for s in plan:
                t0 = time.perf_counter()
                guarded.step(s, parts)
                t1 = time.perf_counter()
                bare.step(**s)
                t2 = time.perf_counter()
                g_ms.append((t1 - t0) * 1e3)
                u_ms.append((t2 - t1) * 1e3)
        results[name] = {
            "overhead_ms": _stats([g - u for g, u in zip(g_ms, u_ms, strict=True)]),
            "guarded_ms": _stats(g_ms),
            "unguarded_ms": _stats(u_ms),
            "parts": {p: _stats(v) for p, v in parts.items()},
            "nodes": len(scene.objects) + len(scene.entities),
            "steps": len(plan) * repeats,
        }
    return results
