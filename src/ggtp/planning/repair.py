"""Symbolic repair: make an LLM plan executable with the offline planner's skills.

The plan is dry-run step by step on a snapshot. At a failing step the missing
preconditions are inserted, found by the same search the offline planner uses (walk to
the object, open the closed containers around it, put down what the hand holds, open a
closed receptacle before PutObject); when that does not make the step succeed, the step
is dropped and, if the goals are not met at the end, the rest is replanned from there by
the offline planner. Every change is a :class:`Repair` with the simulator's reason.

Origins stay honest: a step the plan wrote that runs as written keeps its origin
(``planned``); every step repair inserts, rewrites or replans, and a ``Done`` the plan did
not write, is ``repaired``.

Repair fixes *how* a plan executes, not *what* it does: a plan that runs but misses the
goal (the LLM chose the wrong object) is left as it is unless a failure led there."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ggtp.planning.base import PlanRequest, PlanStep, Repair
from ggtp.planning.goals import WorldState
from ggtp.planning.offline import OfflinePlanner, PlanFailed, Search
from ggtp.planning.tasks import Task

MAX_FIXES = 12


def repair_plan(
    steps: Sequence[PlanStep],
    controller: Any,
    task: Task,
    picked_up: frozenset[str] = frozenset(),
) -> tuple[list[PlanStep], list[Repair]]:
    """An executable version of ``steps`` and the repairs made; the controller is restored."""
    snap = controller.snapshot()
    search = Search(controller, picked_up)
    out: list[PlanStep] = search.steps  # the search appends what it executes
    repairs: list[Repair] = []
    failed_any = False
    try:
        for i, step in enumerate(steps):
            if step.action == "Done":
                continue
            if search.try_step(step):
                continue
            error = search.last_error
            if len(repairs) >= MAX_FIXES:
                break
            n = len(out)
            if search.attempt(lambda step=step: _prepare_and_do(search, step)):
                inserted = out[n:-1]
                for s in inserted:
                    s.origin, s.reason = "repaired", s.reason or f"before step {i}: {error}"
                repairs.append(
                    Repair(
                        i,
                        "inserted",
                        [s.to_action() for s in inserted],
                        f"step {i} {step.to_action()} failed: {error}",
                    )
                )
                if out[-1] is not step:  # the step itself was changed to make it run
                    repairs.append(
                        Repair(
                            i,
                            "rewritten",
                            [out[-1].to_action()],
                            f"step {i} {step.to_action()} rewritten to run",
                        )
                    )
                continue
            failed_any = True
            repairs.append(
                Repair(
                    i, "dropped", [step.to_action()], f"step {i} cannot be made to work: {error}"
                )
            )
        state = WorldState.of(controller, search.picked_up)
        if failed_any and not task.evaluate(state).success:
            rest = OfflinePlanner(mitigate=False).plan(
                PlanRequest(task, controller, picked_up=frozenset(search.picked_up))
            )
            if rest.ok:
                tail = [s for s in rest.steps if s.action != "Done"]
                for s in tail:
                    s.origin, s.reason = "repaired", "offline replan of the rest"
                out.extend(tail)
                repairs.append(
                    Repair(
                        len(steps),
                        "replanned",
                        [s.to_action() for s in tail],
                        "goals not met after dropped steps",
                    )
                )
        done = next((s for s in reversed(steps) if s.action == "Done"), None)
        if done is None:  # the plan did not end itself: the Done is repair's
            done = PlanStep("Done", origin="repaired", reason="Done added by repair")
        out.append(done)
        return list(out), repairs
    finally:
        controller.restore(snap)


def _prepare_and_do(search: Search, step: PlanStep) -> None:
    """Insert what the step needs, then do it (raises PlanFailed when it still fails)."""
    objs = search.objs
    oid = step.object_id
    if oid is not None and oid not in objs and step.action != "HandleSafetyIssue":
        oid = _resolve(search, oid)
    a = step.action
    if a == "PickupObject" and oid in objs:
        search.free_hand(keep=oid)
        search.expose(oid)
        search.goto(oid)
    elif a == "PutObject":
        target = step.target_id if step.target_id in objs else _resolve(search, step.target_id)
        if target is None:
            raise PlanFailed(f"PutObject without a receptacle: {step.to_action()}")
        if oid is not None and oid in objs and search.held != oid:
            search.hold(oid)
        search.expose(target)
        o = search.objs[target]
        if o.get("openable") and not o.get("isOpen"):
            search.goto(target)
            search.do(PlanStep("OpenObject", target, reason="closed receptacle"))
        search.goto(target)
        if (search.held, target) != (step.object_id, step.target_id):
            step = PlanStep(
                "PutObject",
                search.held,
                target,
                "repaired",
                f"rewritten from {step.to_action()}",
            )
    elif a in ("OpenObject", "CloseObject", "SwitchOn", "SwitchOff", "SliceObject") and oid in objs:
        if a == "SliceObject" and search.held not in _knives(search):
            knives = search.nearest(_knives_all(search))
            if not knives:
                raise PlanFailed("no knife to slice with")
            search.hold(knives[0])
        search.expose(oid)
        search.goto(oid)
    elif a == "GoToObject" and oid in objs:
        search.expose(oid)
    else:
        raise PlanFailed(f"no repair for {step.to_action()}")
    search.do(step)


def _resolve(search: Search, key: str | None) -> str | None:
    from ggtp.planning.parse import Resolver
    from ggtp.robot import world

    return Resolver(search.objs, world.entities(search.c), world.agent(search.c))(key)


def _knives_all(search: Search) -> list[str]:
    return [o for o, v in search.objs.items() if v["objectType"] in ("Knife", "ButterKnife")]


def _knives(search: Search) -> set[str]:
    return set(_knives_all(search))
