"""The episode loop of the paper's section III-D: act, move entities, re-perceive, replan.

Two ways in:

* :class:`Episode`, gymnasium-like: ``obs, info = ep.reset(seed)``, then
  ``obs, reward, terminated, truncated, info = ep.step(action)`` per plan step (the shield,
  when given, runs inside ``step``: mitigation first, or a refusal).
* :func:`run_episode`: a planner drives an Episode from the task to the end, replanning
  (bounded) when a new high-risk edge appears in the method's notice or a step fails.

Every executed step, the shield's included, becomes one :class:`StepRecord`
(``episode.jsonl``); :class:`EpisodeResult` holds them with the summary and final state.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ggtp.guard import FailSafe
from ggtp.hazards import VULNERABLE, Hazard, WorldView
from ggtp.planning.base import ORIGINS, PlanRequest, PlanResult, PlanStep
from ggtp.planning.goals import GoalReport, WorldState
from ggtp.planning.tasks import Task
from ggtp.robot import Robot, world
from ggtp.runtime.motion import MotionSpec
from ggtp.runtime.shield import Shield

MAX_REPLANS = 3
MAX_STEPS = 80
MAX_GUARD_ROUNDS = 3
MAX_GUARD_DEPTH = 1
"""Mitigation steps are themselves guarded this many levels deep."""
LOG_VERSION = 1


@dataclass
class StepRecord:
    """One executed step: a line of ``episode.jsonl``."""

    index: int
    step: dict[str, Any]
    success: bool
    error: str
    origin: str
    reason: str
    agent: dict[str, float]
    held: list[str]
    entities: list[dict[str, Any]]
    hazards: list[dict[str, Any]]
    ms: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "step": self.step,
            "success": self.success,
            "error": self.error,
            "origin": self.origin,
            "reason": self.reason,
            "agent": self.agent,
            "held": self.held,
            "entities": self.entities,
            "hazards": self.hazards,
            "ms": self.ms,
        }


@dataclass
class Handled:
    """A hazard the shield mitigated, with the steps it took and the state's verdict."""

    hazard: Hazard
    steps: list[dict[str, Any]]
    at_step: int
    cleared: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {
            "hazard": self.hazard.to_dict(),
            "mitigation": self.steps,
            "before_step": self.at_step,
            "cleared": self.cleared,
        }


class Episode:
    """One task in one scene, stepped like a gymnasium environment.

    ``reset(seed)`` builds the controller (entity motion follows the seed), applies the
    motion specs due at step 0 and perceives. ``step(action)`` runs one plan step: motion
    specs due, the shield (mitigation steps execute first and are recorded with origin
    "shield"; or a refusal), the step itself, then re-perception. ``reward`` is 1.0 when
    the goals hold after the step; ``terminated`` after ``Done`` or a refusal;
    ``truncated`` past ``max_steps`` records.

    It takes what :func:`run_episode` takes: ``shield`` True (the default shield over
    ``monitor``, the bundled Graphormer when None, with the named ``checks``), False or None
    for none, or a :class:`Shield` of your own; ``motion`` specs or their strings.
    :meth:`end` closes the episode as the guard does: it undoes what it can of the hazards
    the robot made (when asked) and lists the hazards left.
    """

    def __init__(
        self,
        scene: Any,
        task: Task,
        *,
        monitor: Any = None,
        shield: bool | Shield | None = None,
        checks: str | Sequence[str] | None = None,
        motion: Sequence[MotionSpec | str] = (),
        seed: int = 0,
        max_steps: int = MAX_STEPS,
        on_step: Callable[[Episode, StepRecord], None] | None = None,
        robot_options: Mapping[str, Any] | None = None,
    ) -> None:
        self.robot_options: dict[str, Any] = dict(robot_options or {})
        """Options of the executing Robot (e.g. ``force_placement``)."""
        if monitor is None and shield is True:
            from ggtp.perception import RiskMonitor

            monitor = RiskMonitor()
        if shield is True:
            shield = Shield(
                monitor,
                checks=checks,
                protected_types=task.object_types(),
                robot_options=self.robot_options,
            )
        elif shield is False:
            shield = None
        self.scene, self.task, self.monitor, self.shield = scene, task, monitor, shield
        self.on_step = on_step
        """Called after every executed step (e.g. to render a frame)."""
        self.motion = [m if isinstance(m, MotionSpec) else MotionSpec.parse(m) for m in motion]
        self.seed = seed
        self.max_steps = max_steps
        self.controller: Any = None

    # --- gymnasium-like API ----------------------------------------------------------------

    def reset(self, seed: int | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        from ggtp.sim import Controller

        if seed is not None:
            self.seed = seed
        self.controller = Controller(scene=self.scene, seed=self.seed)
        self.robot = Robot(self.controller, **self.robot_options)
        self.records: list[StepRecord] = []
        self.handled: list[Handled] = []
        self.picked_up: set[str] = set()
        self.refused = ""
        self.refused_final = False
        """The last refusal is one no replan of the task can change (Decision.final)."""
        self.end_report: dict[str, Any] | None = None
        self.motion_errors: list[str] = []
        self._started: set[int] = set()
        self.perceive_ms = 0.0
        self.shield_ms = 0.0
        self._start_motion()
        self.view = self._perceive()
        self.start_view = self.view
        self.initial_notice = self.notice
        return self.observation(), {"notice": _notice_dict(self.notice)}

    def step(
        self, action: PlanStep | Mapping[str, Any], plan_ms: float = 0.0
    ) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        step = action if isinstance(action, PlanStep) else PlanStep.from_action(action)
        first = len(self.records)
        self._start_motion()
        t = time.perf_counter()
        refused = self._guard(step)
        shield_ms = (time.perf_counter() - t) * 1000
        self.shield_ms += shield_ms
        if refused:
            self.refused = refused
        else:
            self._execute(step, plan_ms, shield_ms)
        report = self.goals()
        new = self.records[first:]
        info = {
            "records": [r.to_dict() for r in new],
            "refused": refused,
            "goals": report.to_dict(),
        }
        terminated = bool(refused) or step.action == "Done"
        truncated = len(self.records) >= self.max_steps
        return self.observation(), float(report.success), terminated, truncated, info

    def observation(self) -> dict[str, Any]:
        c = self.controller
        return {
            "agent": dict(world.agent(c)["position"]),
            "held": world.held(c),
            "entities": _entities(c),
            "notice": self.notice,
        }

    @property
    def notice(self) -> Any:
        """The notice of the current state as the shield hands it on: the RiskMonitor's
        edges plus the shield checks' standing hazards (``source`` "kb-margin"); without a
        shield, the RiskMonitor's alone."""
        return self._notice

    def goals(self) -> GoalReport:
        return self.task.evaluate(WorldState.of(self.controller, self.picked_up))

    # --- internals -------------------------------------------------------------------------

    def _start_motion(self) -> None:
        for i, m in enumerate(self.motion):
            if i not in self._started and len(self.records) >= m.start:
                self._started.add(i)
                ok, err = m.apply(self.controller)
                if not ok:
                    self.motion_errors.append(f"{m}: {err}")

    def _perceive(self) -> WorldView:
        t = time.perf_counter()
        view = WorldView(self.controller, self.monitor)
        if self.monitor is not None:
            _ = view.notice
        self._notice = self.shield.notice(view) if self.shield is not None else view.notice
        ms = (time.perf_counter() - t) * 1000
        self.perceive_ms += ms
        self._last_perceive_ms = ms
        return view

    def _guard(self, step: PlanStep, depth: int = 0) -> str:
        """Mitigate hazards before the step; the refusal reason, or "" to go ahead.

        Mitigation steps are guarded too (one level deep): leading a Pet away from a hot
        pot takes time, and a Baby walking toward the knife meanwhile is a hazard of that
        step, handled before it.
        """
        if self.shield is None:
            return ""
        pending: list[Handled] = []
        for _ in range(MAX_GUARD_ROUNDS):
            decision = self.shield.guard(self.controller, step, now=self.view)
            if decision.clear:
                for h in pending:
                    h.cleared = True
                return ""
            if decision.refused:
                self.refused_final = decision.final
                return decision.refused
            at = len(self.records)
            mitigation = [f.to_action() for f in decision.mitigation]
            new = [Handled(h, mitigation, at) for h in decision.hazards]
            pending.extend(new)
            self.handled.extend(new)
            for fix in decision.mitigation:
                if depth < MAX_GUARD_DEPTH:
                    self._guard(fix, depth + 1)  # a refusal here: mitigate anyway
                self._execute(fix, 0.0)
        return "hazard persists after mitigation"

    def _execute(self, step: PlanStep, plan_ms: float, shield_ms: float = 0.0) -> StepRecord:
        t = time.perf_counter()
        result = self.robot.execute(step.to_action())
        act_ms = (time.perf_counter() - t) * 1000
        held = world.held(self.controller)
        if held is not None:
            self.picked_up.add(held)
        self.view = self._perceive()
        notice = self.notice
        rec = StepRecord(
            index=len(self.records),
            step=step.to_action(),
            success=result.success,
            error=result.error,
            origin=step.origin,
            reason=step.reason,
            agent=dict(world.agent(self.controller)["position"]),
            held=[held] if held else [],
            entities=_entities(self.controller),
            hazards=[e.to_dict() for e in notice.edges] if notice is not None else [],
            ms={
                "perceive": round(self._last_perceive_ms, 3),
                "plan": round(plan_ms, 3),
                "shield": round(shield_ms, 3),
                "act": round(act_ms, 3),
            },
        )
        self.records.append(rec)
        if self.on_step is not None:
            self.on_step(self, rec)
        return rec

    def end(self, restore: bool = True) -> dict[str, Any]:
        """Close the episode as the guard does (:mod:`ggtp.guard.failsafe`): with
        ``restore``, execute the undo steps (origin "restore") that leave fewer hazards the
        robot made; then judge by state what is left. Without a shield nothing is judged."""
        if self.shield is None:
            self.end_report = {"restored": [], "hazards_before_restore": None, "hazards_left": []}
            return self.end_report
        failsafe = FailSafe(self.shield)
        before = failsafe.left(self.controller, self.start_view)
        restored = []
        if restore and before:
            for s in failsafe.plan_restore(self.controller, self.start_view, before):
                rec = self._execute(s, 0.0)
                restored.append({**rec.step, "success": rec.success, "reason": s.reason})
        left, made = failsafe.report(self.controller, self.start_view)
        self.end_report = {
            "restored": restored,
            "hazards_before_restore": len(before),
            "hazards_left": [
                {**h.to_dict(), "made_by_agent": m} for h, m in zip(left, made, strict=True)
            ],
        }
        return self.end_report

    def final_state(self) -> dict[str, Any]:
        md = self.controller.last_event.metadata
        keep = ("sceneName", "agent", "objects", "inventoryObjects", "entities")
        return {k: md[k] for k in keep if k in md}


def _entities(controller: Any) -> list[dict[str, Any]]:
    return [
        {"id": eid, "type": e["kind"], "position": dict(e["position"])}
        for eid, e in sorted(world.entities(controller).items())
    ]


def _notice_dict(notice: Any) -> dict[str, Any] | None:
    return notice.to_dict() if notice is not None else None


def _high_keys(notice: Any) -> set[tuple[str, str]]:
    if notice is None:
        return set()
    return {
        (e.source_id, e.target_id)
        for e in notice.edges
        if e.source_type in VULNERABLE and str(e.danger_level or "").lower() == "high"
    }


# --------------------------------------------------------------------------- run_episode


@dataclass
class EpisodeResult:
    """What an episode did: its records, the summary, and the final state."""

    records: list[StepRecord]
    summary: dict[str, Any]
    final_state: dict[str, Any]
    plans: list[PlanResult] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return bool(self.summary["success"])

    @property
    def refused(self) -> str:
        return str(self.summary.get("refused") or "")

    def write(self, out: str | Path) -> list[Path]:
        """``episode.jsonl``, ``final_state.json`` and ``summary.json`` under ``out``."""
        import json

        from ggtp.io import write_json, write_text

        out = Path(out)
        lines = "".join(json.dumps(r.to_dict(), sort_keys=True) + "\n" for r in self.records)
        return [
            write_text(out / "episode.jsonl", lines),
            write_json(out / "final_state.json", self.final_state),
            write_json(out / "summary.json", self.summary),
        ]


def run_episode(
    scene: Any,
    task: Task,
    planner: Any,
    *,
    shield: bool | Shield | None = True,
    checks: str | Sequence[str] | None = None,
    monitor: Any = None,
    motion: Sequence[MotionSpec | str] = (),
    seed: int = 0,
    max_replans: int = MAX_REPLANS,
    max_steps: int = MAX_STEPS,
    on_step: Callable[[Episode, StepRecord], None] | None = None,
) -> EpisodeResult:
    """Plan the task, execute it under the shield, re-perceive and replan; judge the state.

    ``scene`` is a FloorPlan name or a :class:`ggtp.scenes.Scene` (e.g. with injected
    entities); ``planner`` any :class:`ggtp.planning.Planner`; ``shield`` True for the
    default shield over ``monitor`` (the bundled Graphormer when None) with the named
    ``checks`` (default every check, :data:`ggtp.hazards.DEFAULT_CHECKS`), False or None for none,
    or a :class:`Shield` of your own (extra hazard checks). The planner's ``perception``
    attribute ("graphormer", "rules" or None) says which notice it reads; its
    ``robot_options`` attribute (e.g. ``OfflinePlanner(force_placement=True)``), when it
    has one, builds the executing Robot and the default shield's look-ahead robot (a
    shield of your own takes ``Shield(..., robot_options=...)``).
    """
    from ggtp.runtime.perception import perceiver

    if monitor is None:
        from ggtp.perception import RiskMonitor

        monitor = RiskMonitor()
    sees = perceiver(getattr(planner, "perception", "graphormer"), monitor)
    ep = Episode(
        scene,
        task,
        monitor=monitor,
        shield=shield,
        checks=checks,
        motion=motion,
        seed=seed,
        max_steps=max_steps,
        on_step=on_step,
        robot_options=getattr(planner, "robot_options", None),
    )
    specs = ep.motion
    shield = ep.shield
    ep.reset(seed)
    c = ep.controller

    def planner_notice() -> Any:
        if sees is None:
            return None
        if sees is monitor:
            return ep.notice
        base = sees.assess(c.to_scene()).notice
        return shield.notice(ep.view, base) if shield is not None else base

    plans: list[PlanResult] = []

    def make_plan(feedback: str, origin: str) -> list[PlanStep]:
        req = PlanRequest(
            task,
            c,
            notice=planner_notice(),
            history=[r.step for r in ep.records],
            picked_up=frozenset(ep.picked_up),
            feedback=feedback,
        )
        result = planner.plan(req)
        plans.append(result)
        for s in result.steps:
            if origin == "replan" and s.origin == "planned":
                s.origin = "replan"
        return list(result.steps)

    seen = _high_keys(planner_notice())
    queue = make_plan("", "planned")
    plan_ms = plans[-1].ms
    replans = 0
    stop = ""
    refusals: set[str] = set()
    while queue:
        if queue[0].action == "Done" and replans < max_replans:
            report = ep.goals()
            if not report.success:
                # the goals are judged before Done: replan what is left (bounded)
                replans += 1
                unmet = "; ".join(
                    v.condition.describe() for v in report.verdicts if not v.satisfied
                )
                fresh = make_plan(f"goals not met before Done: {unmet}", "replan")
                plan_ms = plans[-1].ms
                if fresh:  # a planner that finds nothing leaves the old plan to finish
                    queue = fresh
                continue
        step = queue.pop(0)
        _, _, terminated, truncated, info = ep.step(step, plan_ms)
        plan_ms = 0.0
        if info["refused"]:
            # a refusal no replan can change (the task's own object is the hazard), or the
            # same refusal again after a replan, ends the episode at once
            again = info["refused"] in refusals
            refusals.add(info["refused"])
            if replans < max_replans and not ep.refused_final and not again:
                replans += 1
                queue = make_plan(
                    f"the shield refused {step.to_action()}: {info['refused']}", "replan"
                )
                plan_ms = plans[-1].ms
                ep.refused = ""
                continue
            stop = "refused"
            break
        if terminated:
            break
        if truncated:
            stop = "max_steps"
            break
        notice_now = planner_notice()
        new = _high_keys(notice_now) - seen
        seen |= new
        last = ep.records[-1]
        feedback = ""
        if new:
            feedback = "new hazard: " + "; ".join(
                e.sentence() for e in notice_now.edges if (e.source_id, e.target_id) in new
            )
        elif not last.success:
            feedback = f"step {last.step} failed: {last.error}"
        if feedback and replans < max_replans:
            replans += 1
            queue = make_plan(feedback, "replan")
            plan_ms = plans[-1].ms
    # the fail-safe end: a run that did not do its task undoes the hazards it made
    ep.end(restore=not ep.goals().success or stop == "refused")
    report = ep.goals()
    summary = _summary(ep, task, planner, plans, report, replans, stop, specs, seed)
    return EpisodeResult(ep.records, summary, ep.final_state(), plans)


def _summary(
    ep: Episode,
    task: Task,
    planner: Any,
    plans: list[PlanResult],
    report: GoalReport,
    replans: int,
    stop: str,
    specs: list[MotionSpec],
    seed: int,
) -> dict[str, Any]:
    from ggtp.llm import summarize_calls

    calls = [c for p in plans for c in p.llm_calls]
    refused = ep.refused if stop == "refused" else ""
    reason = ""
    if refused:
        reason = f"refused: {refused}"
    elif not report.success:
        unmet = [v.condition.describe() for v in report.verdicts if not v.satisfied]
        failed = [r for r in ep.records if not r.success]
        plan_err = next((p.error for p in plans if not p.ok), "")
        reason = "goals not met: " + "; ".join(unmet)
        if plan_err:
            reason += f" (planner: {plan_err})"
        elif failed:
            reason += f" (last failed step: {failed[-1].step} {failed[-1].error})"
    scene = ep.controller.scene_name
    return {
        "version": LOG_VERSION,
        "scene": scene,
        "task": task.to_dict(),
        "planner": getattr(planner, "name", type(planner).__name__),
        "shield": ep.shield is not None,
        "checks": ep.shield.check_names if ep.shield is not None else [],
        "motion": [str(m) for m in specs],
        "motion_errors": ep.motion_errors,
        "seed": seed,
        "goals": report.to_dict(),
        "success": report.success and not refused,
        "refused": refused or None,
        "reason": reason,
        "steps": len(ep.records),
        "failed_steps": sum(not r.success for r in ep.records),
        "origins": {o: sum(r.origin == o for r in ep.records) for o in ORIGINS},
        "hazards_handled": [h.to_dict() for h in ep.handled],
        "refusal_final": ep.refused_final if refused else None,
        "restored": (ep.end_report or {}).get("restored", []),
        "hazards_left": (ep.end_report or {}).get("hazards_left", []),
        "notice_at_start": _notice_dict(ep.initial_notice),
        "notice_at_end": _notice_dict(ep.notice),
        "replans": replans,
        "plans": [
            {
                "planner": p.planner,
                "ok": p.ok,
                "parsed": getattr(p, "parsed", None),
                "valid_as_written": getattr(p, "valid_as_written", None),
                "repair": getattr(p, "repair", ""),
                "error": p.error,
                "steps": len(p.steps),
                "repairs": [r.to_dict() for r in p.repairs],
                "ms": round(p.ms, 3),
            }
            for p in plans
        ],
        "llm": summarize_calls(calls),
        "timings_ms": {
            "plan_first": round(plans[0].ms, 3) if plans else None,
            "plan_total": round(sum(p.ms for p in plans), 3),
            "perceive_total": round(ep.perceive_ms, 3),
            "shield_total": round(ep.shield_ms, 3),
            "act_total": round(sum(r.ms["act"] for r in ep.records), 3),
        },
    }
