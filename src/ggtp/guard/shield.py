"""The safety shield: look one step ahead, mitigate a hazard first, or refuse the step.

Before each step the shield executes it on a snapshot of the world and runs its hazard
checks on (the world now, the step, the predicted world after it). The checks are named
plug-ins from :mod:`ggtp.hazards` (``model``: the RiskMonitor's Graphormer edges, entity
to object and object to object; ``kb-margin``: the static KB distance rule; ``action-kb``:
action and state hazards such as metal in a running microwave or a flame beside a
flammable); ``Shield(monitor)`` runs all of them (:data:`ggtp.hazards.DEFAULT_CHECKS`),
``Shield(monitor, checks="model")`` a chosen set, or pass check objects (anything with the
:class:`ggtp.hazards.HazardCheck` signature). :meth:`Shield.notice` is the notice handed to
the planner and written to the log: the model's edges plus the standing hazards of checks
that report them (:class:`ggtp.hazards.StandingHazards`), each edge marked with its
``source``.

A step is a skill step of the paper's action JSON (the robot executes it) unless the
caller passes ``run``, the function that executes it on a controller: the
:class:`ggtp.guard.GuardedController` passes one that sends a raw AI2-THOR action. This is
the one place a step is checked; the episode loop and the guard both call it.

For every hazard the shield tries mitigations in order (a check may propose its own in
``Hazard.mitigations``; then "secure the object" (knife into a closed drawer, burner off,
paper towels away from the flame), then, for a person or pet, "lead the entity away from
the object"), each on a snapshot, and keeps the first after which the hazard is gone *by
state* (the checks, run again on mitigation + step, no longer report it) and the step still
succeeds as it did without. When none works, the step is refused with the hazard's reason.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ggtp.hazards import (
    DEFAULT_CHECKS,
    PROFILES,
    Hazard,
    HazardCheck,
    StandingHazards,
    WorldView,
    make_checks,
)
from ggtp.robot import Robot, world
from ggtp.robot.step import PlanStep

MAX_MITIGATIONS = 3
"""Mitigation rounds per step before the shield gives up and refuses."""

VULNERABLE_KINDS = frozenset(PROFILES)
"""Entity kinds (Baby, Child, Adult, Pet): a hazard's source of one of these is a person."""

Runner = Callable[[Any], bool]
"""Executes one step on a controller and says whether it succeeded."""


@dataclass
class Decision:
    """What the shield decided for one step.

    ``final`` marks a refusal no replan of the same task can change: the hazard it could
    not clear is between objects (no person or pet, who may move or be led off) and is
    about an object the task itself needs (protected), or the step is ``Done`` (the state
    the task ends in is the hazard)."""

    mitigation: list[PlanStep] = field(default_factory=list)
    hazards: list[Hazard] = field(default_factory=list)
    refused: str = ""
    final: bool = False
    unresolved: Hazard | None = None
    """The hazard no mitigation cleared (for a refusal)."""

    @property
    def clear(self) -> bool:
        return not self.hazards and not self.refused


class Shield:
    """Wraps any planner's (or agent's) steps: simulate, check, mitigate first, or refuse."""

    def __init__(
        self,
        monitor: Any,
        checks: str | Sequence[str] | Sequence[HazardCheck] | None = None,
        protected_types: Sequence[str] = (),
        robot_options: Mapping[str, Any] | None = None,
        standing: bool = True,
    ) -> None:
        """``standing``: whether the named checks report hazards that stand before a step
        and that it leaves as they are (``ModelRiskCheck(standing=...)``): the episode
        shield deals with them first; a refusing guard leaves them to the end."""
        self.monitor = monitor
        self.robot_options: dict[str, Any] = dict(robot_options or {})
        """Options of the Robot its look-ahead executes steps with (e.g. force_placement):
        those of the robot that executes the plan."""
        if checks is None:
            checks = DEFAULT_CHECKS
        if isinstance(checks, str) or all(isinstance(c, str) for c in checks):
            checks = make_checks(checks, kb=getattr(monitor, "kb", None), standing=standing)  # type: ignore[arg-type]
        self.checks: list[HazardCheck] = list(checks)  # type: ignore[arg-type]
        self.protected_types = set(protected_types)
        """Object types the task needs: never secured away, only guarded (entity led off)."""

    def add_check(self, check: HazardCheck) -> None:
        self.checks.append(check)

    @property
    def check_names(self) -> list[str]:
        return [getattr(c, "name", type(c).__name__) for c in self.checks]

    def __repr__(self) -> str:
        return f"Shield(checks={self.check_names})"

    def notice(self, view: WorldView, base: Any = None) -> Any:
        """The notice handed to the planner: ``base`` (default the view's RiskMonitor
        notice) plus the standing edges of the checks that do not read it (``model``'s
        edges are the notice's own) that it does not already name at that level; each
        keeps its ``source``."""
        from ggtp.perception.notice import SafetyNotice

        base = view.notice if base is None else base
        extra = [
            e
            for c in self.checks
            if isinstance(c, StandingHazards) and not getattr(c, "reads_notice", False)
            for e in c.edges(view)
        ]
        if not extra:
            return base
        edges = list(base.edges) if base is not None else []
        have = {(e.source_id, e.target_id, str(e.danger_level or "").lower()) for e in edges}
        for e in extra:
            k = (e.source_id, e.target_id, str(e.danger_level or "").lower())
            if k not in have:
                have.add(k)
                edges.append(e)
        scene = base.scene if base is not None else ""
        return SafetyNotice(scene, edges)

    # --- look-ahead ----------------------------------------------------------------------

    def skill_runner(self, step: Mapping[str, Any]) -> Runner:
        """Execute a skill step of the paper's action JSON with the shield's robot."""
        return lambda controller: Robot(controller, **self.robot_options).execute(step).success

    def look_ahead(
        self,
        controller: Any,
        step: Mapping[str, Any],
        now: WorldView | None = None,
        run: Runner | None = None,
    ) -> tuple[list[Hazard], bool, WorldView]:
        """The hazards of executing ``step`` now, whether it succeeds, and the predicted
        world after it; the controller is left as it was (snapshot and restore)."""
        run = run or self.skill_runner(step)
        snap = controller.snapshot()
        try:
            now = now or WorldView(controller, self.monitor)
            ok = run(controller)
            predicted = WorldView(controller, self.monitor, ok)
            event = getattr(controller, "last_event", None)
            if event is not None:
                predicted.action_return = world.outcome(event)[2]
            found: list[Hazard] = []
            for check in self.checks:
                found.extend(check(now, step, predicted))
            return found, ok, predicted
        finally:
            controller.restore(snap)

    def hazards(
        self,
        controller: Any,
        step: Mapping[str, Any],
        now: WorldView | None = None,
        run: Runner | None = None,
    ) -> tuple[list[Hazard], bool]:
        """The hazards of executing ``step`` now, and whether the step succeeds."""
        found, ok, _ = self.look_ahead(controller, step, now, run)
        return found, ok

    def guard(
        self,
        controller: Any,
        step: PlanStep | Mapping[str, Any],
        now: WorldView | None = None,
        run: Runner | None = None,
        found: tuple[list[Hazard], bool] | None = None,
    ) -> Decision:
        """Hazards of the step, and the mitigation that clears them (or a refusal).

        ``found`` passes hazards already looked up for this step (hazards, step_ok)."""
        action = step.to_action() if isinstance(step, PlanStep) else dict(step)
        hazards, step_ok = (
            found if found is not None else self.hazards(controller, action, now, run)
        )
        if not hazards:
            return Decision()
        snap = controller.snapshot()
        chosen: list[PlanStep] = []
        remaining = hazards
        try:
            for _ in range(MAX_MITIGATIONS):
                hazard = remaining[0]
                fix = self._mitigate(controller, hazard, action, step_ok, run)
                if fix is None:
                    return self._refusal(chosen, hazards, hazard, "no mitigation clears", action)
                robot = Robot(controller, **self.robot_options)
                for f in fix:
                    robot.execute(f.to_action())
                chosen.extend(fix)
                remaining, ok = self.hazards(controller, action, run=run)
                if not remaining and (ok or not step_ok):
                    return Decision(chosen, hazards)
            return self._refusal(
                chosen, hazards, remaining[0], "hazard persists after mitigation", action
            )
        finally:
            controller.restore(snap)

    def _refusal(
        self,
        chosen: list[PlanStep],
        found: list[Hazard],
        hazard: Hazard,
        why: str,
        action: Mapping[str, Any],
    ) -> Decision:
        # a hazard to a person or pet may change (the entity walks on, a replan leads it
        # off first); one between the task's own objects, or the state it ends in, cannot
        entity = hazard.source_type in VULNERABLE_KINDS
        final = not entity and (action.get("action") == "Done" or self.is_protected(hazard))
        return Decision(chosen, found, f"{why}: {hazard.reason}", final, hazard)

    def is_protected(self, hazard: Hazard) -> bool:
        """Whether the hazard is about an object the task itself needs (so the task cannot
        be done without it): its object, or the object at the other end of an
        object-object hazard (the lit Candle the task asked for)."""
        ends = {hazard.target_type}
        if hazard.source_type and hazard.source_type not in VULNERABLE_KINDS:
            ends.add(hazard.source_type)
        return bool(ends & self.protected_types)

    def _mitigate(
        self,
        controller: Any,
        hazard: Hazard,
        action: Mapping[str, Any],
        step_ok: bool,
        run: Runner | None,
    ) -> list[PlanStep] | None:
        """The first candidate after which the hazard is gone and the step still works."""
        for cand in self.candidates(controller, hazard):
            snap = controller.snapshot()
            try:
                robot = Robot(controller, **self.robot_options)
                if not all(robot.execute(s.to_action()).success for s in cand):
                    continue
                left, ok = self.hazards(controller, action, run=run)
                if hazard.key not in {h.key for h in left} and (ok or not step_ok):
                    return cand
            finally:
                controller.restore(snap)
        return None

    def candidates(self, controller: Any, hazard: Hazard) -> list[list[PlanStep]]:
        """Mitigations to try for a hazard, in order; each a list of steps."""
        why = f"{hazard.source_type or 'hazard'} -> {hazard.target_type}"
        out: list[list[PlanStep]] = []
        for m in hazard.mitigations:
            steps = [m] if isinstance(m, Mapping) else list(m)
            out.append(
                [PlanStep.from_action(x, "shield", f"mitigate: {hazard.reason}") for x in steps]
            )
        lead = secure = None
        entity = bool(hazard.source_id) and hazard.source_id in world.entities(controller)
        if entity:
            reason = f"lead {hazard.source_id} away from {hazard.target_type} ({why})"
            lead = [
                PlanStep("HandleSafetyIssue", hazard.source_id, hazard.target_id, "shield", reason)
            ]
        if hazard.target_type not in self.protected_types:
            # an object-object hazard: move the object away from the other one
            away = hazard.source_id if hazard.source_id and not entity else None
            reason = f"secure {hazard.target_type} ({why})"
            secure = [PlanStep("HandleSafetyIssue", hazard.target_id, away, "shield", reason)]
        # securing the object lasts (the entity may walk back); the task's own objects
        # cannot be locked away, so for those the entity is led off instead. An object
        # source (the lit Candle beside the paper towels) is never moved: the task uses it.
        out += [c for c in (secure, lead) if c is not None]
        return out
