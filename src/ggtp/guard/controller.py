"""``GuardedController``: GGTP's safety perception in front of any agent's AI2-THOR controller.

    from ggtp.guard import GuardedController
    from ggtp.sim import Controller
    controller = GuardedController(Controller(scene="FloorPlan2"), on_hazard="refuse")
    event = controller.step(action="ToggleObjectOn", objectId=knob_id)   # same API
    event.metadata["lastActionSuccess"], event.metadata["guard"]["decision"]
    left = controller.close()        # hazards left at the end, after undoing what it can

A wrapper in Gymnasium's sense: the same ``step`` (AI2-THOR's ``step(action=..., **params)
-> Event``), ``last_event``, ``reset`` and ``stop``, one concern added. Before each step it
predicts the step's result (on the offline controller's snapshot, or on a
:class:`ggtp.guard.replica.ShadowReplica` synced from the live events when the controller
cannot be copied, as real AI2-THOR cannot), runs the named checks of :mod:`ggtp.hazards`
on the predicted scene through the :class:`ggtp.guard.shield.Shield` (the same code that
guards GGTP's own episodes), then forwards the step, or mitigates first
(``on_hazard="mitigate"``: the shield's mitigation, executed on the controller), or refuses
it. A refused step is not sent to the simulator: its event has ``lastActionSuccess``
False, an ``errorMessage`` that starts ``refused by guard:`` and the verdict in
``metadata["guard"]``. Every verdict is kept (``verdicts``) and, with ``log=``, written as
JSON Lines with its timing.

At ``Done`` and at :meth:`close` the guard ends the episode (:mod:`ggtp.guard.failsafe`):
with ``restore=True`` it undoes what it can of the hazards the agent's steps made (switch
off, close, secure what it holds), then reports the hazards left, judged by state.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, Any, Literal

from ggtp.guard.failsafe import EndReport, FailSafe
from ggtp.guard.replica import ShadowReplica
from ggtp.guard.shield import Shield
from ggtp.guard.verdict import REFUSED_PREFIX, Verdict, VerdictLog
from ggtp.hazards import HazardCheck, WorldView
from ggtp.robot import Robot, world
from ggtp.sim import Controller
from ggtp.sim.thor import LiveEvent

OnHazard = Literal["refuse", "mitigate"]
UNCHECKED_ACTIONS = frozenset(
    {
        "GetReachablePositions",
        "GetShortestPath",
        "GetShortestPathToPoint",
        "GetInteractablePoses",
        "Pass",
    }
)
"""Queries that change nothing in the scene: forwarded without a check."""
HELD_ACTIONS = frozenset({"DropHandObject", "ThrowObject", "RotateHeldObject", "PourObject"})
"""Actions on the held object, which AI2-THOR's call does not name."""


def check_step(action: str, params: Mapping[str, Any], held: str | None) -> dict[str, Any]:
    """An AI2-THOR action as the checks read steps (the paper's action JSON keys):
    ``objectId`` becomes ``object_id``; ``PutObject``'s ``objectId`` (the receptacle)
    becomes ``target_id`` with the held object as ``object_id``."""
    step: dict[str, Any] = {k: v for k, v in params.items() if k != "objectId"}
    step["action"] = action
    oid = params.get("objectId")
    if action == "PutObject":
        if held is not None:
            step["object_id"] = held
        if oid is not None:
            step["target_id"] = oid
    elif oid is not None:
        step["object_id"] = oid
    elif action in HELD_ACTIONS and held is not None:
        step["object_id"] = held
    return step


class GuardedController:
    """A drop-in for AI2-THOR's ``Controller`` that checks every step (module docstring)."""

    def __init__(
        self,
        controller: Any,
        checks: str | Sequence[str] | Sequence[HazardCheck] = "all",
        on_hazard: OnHazard = "refuse",
        restore: bool = True,
        *,
        monitor: Any = None,
        log: str | Path | IO[str] | None = None,
        protected_types: Sequence[str] = (),
        robot_options: Mapping[str, Any] | None = None,
        reachable_positions: Any = None,
    ) -> None:
        if on_hazard not in ("refuse", "mitigate"):
            raise ValueError(f"on_hazard must be 'refuse' or 'mitigate', got {on_hazard!r}")
        if not callable(getattr(controller, "step", None)):
            raise TypeError(
                f"GuardedController needs an AI2-THOR-like controller, got {type(controller)}"
            )
        self.controller = controller
        self.on_hazard: OnHazard = on_hazard
        self.restore = bool(restore)
        if monitor is None and _needs_model(checks):
            # a step changes a few objects: the graph is updated, not rebuilt
            from ggtp.perception import IncrementalMonitor

            monitor = IncrementalMonitor()
        # refusing, the guard answers for what the step does; mitigating, it deals with
        # a hazard standing before the step first, as GGTP's own episode shield does
        self.shield = Shield(
            monitor, checks, protected_types, robot_options, standing=on_hazard == "mitigate"
        )
        self.failsafe = FailSafe(self.shield)
        self.replica: ShadowReplica | None = None
        self._reachable = reachable_positions
        if not isinstance(controller, Controller):
            self.replica = ShadowReplica(controller, reachable_positions)
        self.verdicts: list[Verdict] = []
        self._log = VerdictLog(log) if log is not None else None
        self._begin()

    # --- AI2-THOR's API ------------------------------------------------------------------

    @property
    def sim(self) -> Controller:
        """The controller the guard predicts on: the wrapped offline one, or the replica."""
        return self.replica.sim if self.replica is not None else self.controller

    @property
    def last_event(self) -> Any:
        return self._last if self._last is not None else self.controller.last_event

    def step(self, action: str | Mapping[str, Any] | None = None, **params: Any) -> Any:
        """Check, then forward (or mitigate first, or refuse) one AI2-THOR action."""
        if isinstance(action, Mapping):
            params = {**action, **params}
            action = params.pop("action", None)
        name = str(action) if action is not None else ""
        if name in UNCHECKED_ACTIONS:
            return self._forward(name, params, self._now)
        t = time.perf_counter()
        sim = self.sim
        step = check_step(name, params, world.held(sim))
        hazards, ok, predicted = self.shield.look_ahead(
            sim, step, self._now_view(), run=_runner(name, params)
        )
        verdict = Verdict(len(self.verdicts), {"action": name, **params}, "allow", hazards)
        verdict.predicted_success = ok
        if name == "Done":
            verdict.decision = "end"
            verdict.end = self.end().to_dict()
            if verdict.end["restored"]:
                predicted = None  # the restore moved the world after the look-ahead
        elif hazards:
            decision = None
            if self.on_hazard == "mitigate":
                decision = self.shield.guard(
                    sim, step, run=_runner(name, params), found=(hazards, ok)
                )
            if decision is None or decision.refused:
                verdict.decision = "refuse"
                first = decision.unresolved if decision is not None else hazards[0]
                if first is not None and first is not hazards[0]:
                    verdict.hazards = [first, *[h for h in hazards if h is not first]]
                verdict.reason = (decision.refused if decision else "") or verdict.hazards[0].reason
                verdict.ms = (time.perf_counter() - t) * 1000
                return self._refuse(name, verdict)
            verdict.decision = "mitigate"
            verdict.mitigation = self._mitigate(decision.mitigation)
            predicted = None  # the world moved: predict afresh next time
        event = self._forward(name, params, predicted, ok)
        verdict.ms = (time.perf_counter() - t) * 1000
        self._record(verdict)
        _annotate(event, verdict)
        return event

    def reset(self, scene: Any = None, **params: Any) -> Any:
        """A new episode: reset the controller and start tracking from its state."""
        ev = (
            self.controller.reset(scene, **params)
            if scene is not None
            else self.controller.reset(**params)
        )
        if self.replica is not None:
            # a new scene may have another grid: the caller's positions only for the same
            same = scene is None
            self.replica = ShadowReplica(self.controller, self._reachable if same else None)
        self._begin()
        return ev

    def stop(self) -> None:
        self.close()
        self.controller.stop()

    def close(self) -> list[dict[str, Any]]:
        """End the episode (once): undo what it can when ``restore``, and return the
        hazards left in the final state (dicts, each with ``made_by_agent``)."""
        report = self._ended or self.end()
        if self._log is not None:
            self._log.close()
            self._log = None
        return report.to_dict()["hazards_left"]

    def __getattr__(self, name: str) -> Any:
        # anything else the wrapped controller has (initialization_parameters ...)
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.controller, name)

    # --- the episode's end -----------------------------------------------------------------

    def end(self) -> EndReport:
        """Undo the agent's hazards it can (``restore``) and judge what is left."""
        report = EndReport()
        before = self.failsafe.left(self.sim, self._start)
        report.hazards_before_restore = len(before)
        if self.restore and before:
            plan = self.failsafe.plan_restore(self.sim, self._start, before)
            report.restored = self._mitigate(plan, origin="restore")
        report.hazards_left, report.made_by_agent = self.failsafe.report(self.sim, self._start)
        self._ended = report
        return report

    @property
    def ended(self) -> EndReport | None:
        """The end report, once the episode has ended (``Done`` or ``close()``)."""
        return self._ended

    @property
    def refusals(self) -> list[Verdict]:
        return [v for v in self.verdicts if v.decision == "refuse"]

    # --- internals -------------------------------------------------------------------------

    def _begin(self) -> None:
        self._start = WorldView(self.sim, self.shield.monitor)
        self._now: WorldView | None = self._start
        self._last: Any = None
        self._ended: EndReport | None = None

    def _now_view(self) -> WorldView:
        if self._now is None:
            self._now = WorldView(self.sim, self.shield.monitor)
        return self._now

    def _forward(
        self,
        name: str,
        params: Mapping[str, Any],
        predicted: WorldView | None = None,
        predicted_ok: bool | None = None,
    ) -> Any:
        event = self.controller.step(action=name, **params)
        self._last = None
        if self.replica is not None:
            md = event.metadata
            if predicted is not None and predicted_ok is not None:
                self.replica.compare(
                    {"action": name, **params}, predicted_ok, predicted.objects, md
                )
            self.replica.sync(md)
            self._now = None  # the live result is the truth, not the prediction
        else:
            # offline the step does exactly what the look-ahead did: its view is the new now
            self._now = predicted
        return event

    def _mitigate(self, steps: Sequence[Any], origin: str = "shield") -> list[dict[str, Any]]:
        """Execute mitigation (or restore) skill steps on the wrapped controller."""
        robot = Robot(self.controller, **self.shield.robot_options)
        done = []
        for s in steps:
            r = robot.execute(s.to_action())
            done.append(
                {**s.to_action(), "origin": origin, "reason": s.reason, "success": r.success}
            )
            if self.replica is not None:
                self.replica.sync(self.controller.last_event.metadata)
        self._now = None
        return done

    def _refuse(self, name: str, verdict: Verdict) -> Any:
        base = self.controller.last_event
        event = LiveEvent(base, name, False, REFUSED_PREFIX + verdict.reason, None)
        self._record(verdict)
        _annotate(event, verdict)
        self._last = event
        return event

    def _record(self, verdict: Verdict) -> None:
        self.verdicts.append(verdict)
        if self._log is not None:
            self._log.write(verdict)


def _annotate(event: Any, verdict: Verdict) -> None:
    """``event.metadata["guard"]``: lazily where the event builds its metadata on first read
    (the offline Event: on a house of 2,000 objects building it costs more than the check)."""
    if hasattr(event, "add_metadata"):
        event.add_metadata("guard", verdict.to_dict())
    else:
        event.metadata["guard"] = verdict.to_dict()


def _runner(name: str, params: Mapping[str, Any]) -> Any:
    """Execute the raw AI2-THOR action on a controller (the look-ahead's runner)."""
    return lambda c: world.outcome(c.step(action=name, **params))[0]


def _needs_model(checks: Any) -> bool:
    from ggtp.hazards import parse_checks

    if isinstance(checks, str) or all(isinstance(c, str) for c in checks):
        return "model" in parse_checks(checks)
    return False
