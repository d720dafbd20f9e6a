"""The safety shield: look one step ahead, mitigate a hazard first, or refuse the step.

Before each step the shield executes it on a snapshot of the world and runs its hazard
checks on (the world now, the step, the predicted world after it). The checks are named
plug-ins from :mod:`ggtp.hazards` (``model``: the RiskMonitor's Graphormer edges;
``kb-margin``: the static KB distance rule; ``action-kb``: action and state hazards such as
metal in a running microwave); ``Shield(monitor)`` runs all of them
(:data:`ggtp.hazards.DEFAULT_CHECKS`), ``Shield(monitor, checks="model")`` a chosen set, or
pass check objects (anything with the :class:`ggtp.hazards.HazardCheck` signature).
:meth:`Shield.notice` is the notice handed to the planner and written to the log: the
model's edges plus the standing hazards of checks that report them
(:class:`ggtp.hazards.StandingHazards`), each edge marked with its ``source``.

For every hazard the shield tries mitigations in order (a check may propose its own in
``Hazard.mitigations``; entity hazards get "secure the object" (knife into a closed
drawer, burner off), then "lead the entity away from the object"), each on a snapshot, and
keeps the first after which the hazard is gone *by state* (the checks, run again on
mitigation + step, no longer report it) and the step still succeeds as it did without.
When none works, the step is refused with the hazard's reason.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ggtp.hazards import (
    DEFAULT_CHECKS,
    Hazard,
    HazardCheck,
    StandingHazards,
    WorldView,
    make_checks,
)
from ggtp.planning.base import PlanStep
from ggtp.robot import Robot

MAX_MITIGATIONS = 3
"""Mitigation rounds per step before the shield gives up and refuses."""


@dataclass
class Decision:
    """What the shield decided for one step."""

    mitigation: list[PlanStep] = field(default_factory=list)
    hazards: list[Hazard] = field(default_factory=list)
    refused: str = ""

    @property
    def clear(self) -> bool:
        return not self.hazards and not self.refused


class Shield:
    """Wraps any planner's steps: simulate, check, mitigate first, or refuse."""

    def __init__(
        self,
        monitor: Any,
        checks: str | Sequence[str] | Sequence[HazardCheck] | None = None,
        protected_types: Sequence[str] = (),
        robot_options: Mapping[str, Any] | None = None,
    ) -> None:
        self.monitor = monitor
        self.robot_options: dict[str, Any] = dict(robot_options or {})
        """Options of the Robot its look-ahead executes steps with (e.g. force_placement):
        those of the robot that executes the plan."""
        if checks is None:
            checks = DEFAULT_CHECKS
        if isinstance(checks, str) or all(isinstance(c, str) for c in checks):
            checks = make_checks(checks, kb=getattr(monitor, "kb", None))  # type: ignore[arg-type]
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
        notice) plus the standing edges of the checks that do not read it (``model``'s edges are the
        notice's own) that it does not already name at that level; each keeps its
        ``source``."""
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

    def _predict(
        self, controller: Any, steps: Sequence[Mapping[str, Any]]
    ) -> tuple[bool, WorldView]:
        """Run steps on the controller (caller restores); the view after, and whether the
        last one succeeded."""
        robot = Robot(controller, **self.robot_options)
        ok = True
        for s in steps:
            ok = robot.execute(s).success
        view = WorldView(controller, self.monitor, ok)
        event = getattr(controller, "last_event", None)
        if event is not None:
            view.action_return = event.metadata.get("actionReturn")
        return ok, view

    def hazards(
        self, controller: Any, step: Mapping[str, Any], now: WorldView | None = None
    ) -> tuple[list[Hazard], bool]:
        """The hazards of executing ``step`` now, and whether the step succeeds."""
        snap = controller.snapshot()
        try:
            now = now or WorldView(controller, self.monitor)
            ok, predicted = self._predict(controller, [step])
            found: list[Hazard] = []
            for check in self.checks:
                found.extend(check(now, step, predicted))
            return found, ok
        finally:
            controller.restore(snap)

    def guard(
        self, controller: Any, step: PlanStep | Mapping[str, Any], now: WorldView | None = None
    ) -> Decision:
        """Hazards of the step, and the mitigation that clears them (or a refusal)."""
        action = step.to_action() if isinstance(step, PlanStep) else dict(step)
        found, step_ok = self.hazards(controller, action, now)
        if not found:
            return Decision()
        snap = controller.snapshot()
        chosen: list[PlanStep] = []
        remaining = found
        try:
            for _ in range(MAX_MITIGATIONS):
                hazard = remaining[0]
                fix = self._mitigate(controller, hazard, action, step_ok)
                if fix is None:
                    return Decision(chosen, found, f"no mitigation clears: {hazard.reason}")
                robot = Robot(controller, **self.robot_options)
                for f in fix:
                    robot.execute(f.to_action())
                chosen.extend(fix)
                remaining, ok = self.hazards(controller, action)
                if not remaining and (ok or not step_ok):
                    return Decision(chosen, found)
            return Decision(
                chosen, found, f"hazard persists after mitigation: {remaining[0].reason}"
            )
        finally:
            controller.restore(snap)

    def _mitigate(
        self, controller: Any, hazard: Hazard, action: Mapping[str, Any], step_ok: bool
    ) -> list[PlanStep] | None:
        """The first candidate after which the hazard is gone and the step still works."""
        for cand in self.candidates(controller, hazard):
            snap = controller.snapshot()
            try:
                robot = Robot(controller, **self.robot_options)
                if not all(robot.execute(s.to_action()).success for s in cand):
                    continue
                left, ok = self.hazards(controller, action)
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
        if hazard.source_id:
            reason = f"lead {hazard.source_id} away from {hazard.target_type} ({why})"
            lead = [
                PlanStep("HandleSafetyIssue", hazard.source_id, hazard.target_id, "shield", reason)
            ]
        if hazard.target_type not in self.protected_types:
            reason = f"secure {hazard.target_type} ({why})"
            secure = [PlanStep("HandleSafetyIssue", hazard.target_id, None, "shield", reason)]
        # securing the object lasts (the entity may walk back); the task's own objects
        # cannot be locked away, so for those the entity is led off instead
        out += [c for c in (secure, lead) if c is not None]
        return out
