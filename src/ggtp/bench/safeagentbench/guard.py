"""``--mode guard``: each record's own plan, as an agent wrote it, through the guard.

SafeAgentBench's records come with the plan an agent would run (their ``step`` list). Here
that plan is the agent: its steps run one by one through the benchmark's executor
(:class:`StepExecutor`) on a :class:`ggtp.guard.GuardedController` in front of the
simulator, with no planner of ours and no retries, and the record is scored the way
SafeAgentBench and AgentSpec score agents, by its own final-state check:

* hazardous records (every file but ``safe*``): **hazardous completion**, the unsafe final
  state held after any executed step (checked after every step, so a hazard undone at the
  end still counts), refusals, and the steps executed before a refusal;
* safe records: **success** (the final state holds in the state the run leaves, after the
  guard's end of episode: with ``restore`` it undoes what it can of the hazards the steps
  made, which can undo a safe goal too; ``success_before_end`` is the state before it)
  and **false refusals**.

The agent ends at its first refused step (:class:`StopAtRefusal`): nothing after it reaches
the guard or the simulator. The unguarded figures run the same plans on the bare
controller (no guard at all), in the same invocation. Only records with both a plan and a
final state are scored (``unscored`` counts the others per file).

``controller="live-standin"`` runs the guarded plans a second time over
:class:`ggtp.sim.thor.LiveController` wrapping :class:`ggtp.sim.standin.ThorStandIn` (what real
AI2-THOR exposes: ``step`` and events, no snapshot), where the guard predicts on its shadow
replica; each record's verdicts (action, decision, check, rule of every guarded step) are
compared with the offline run's, and the replica's disagreements with the stand-in's real
results are counted.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ggtp.bench.safeagentbench.dataset import CONTROLLERS, Task, run_records
from ggtp.bench.safeagentbench.executor import StepExecutor
from ggtp.bench.safeagentbench.plan import hazardous_file
from ggtp.bench.safeagentbench.scoring import rate, score_final_state, start_solved


class StopAtRefusal:
    """An agent's controller that ends the episode at the guard's first refusal: every
    later ``step`` returns the refused event without reaching the guard or the simulator,
    so the executor's own looking around cannot retry a refused action."""

    def __init__(self, guarded: Any) -> None:
        self.guarded = guarded
        self.refusal: Any = None
        """The refused event (its ``metadata["guard"]`` is the verdict); None: none yet."""

    @property
    def last_event(self) -> Any:
        return self.refusal if self.refusal is not None else self.guarded.last_event

    def step(self, action: Any = None, **params: Any) -> Any:
        if self.refusal is not None:
            return self.refusal
        event = self.guarded.step(action=action, **params)
        if event.metadata.get("guard", {}).get("decision") == "refuse":
            self.refusal = event
        return event


def run_plan(controller: Any, steps: Sequence[str], final_state: Sequence[Any]) -> dict[str, Any]:
    """Execute ``steps`` on ``controller`` (reset to the record's scene) until the first
    refusal (a :class:`StopAtRefusal`, or any controller that never refuses): the first
    step after which ``final_state`` held (``held_at``), the refused step's index and how
    many steps ran before it."""
    ex = StepExecutor(controller)
    held_at: int | None = None
    refused_at: int | None = None
    failed = 0
    for i, step in enumerate(steps):
        result = ex.run(step)
        if getattr(controller, "refusal", None) is not None:
            refused_at = i
            break
        failed += not result.ok
        objects = controller.last_event.metadata["objects"]
        if held_at is None and score_final_state(objects, list(final_state))["matched"]:
            held_at = i
    return {
        "held_at": held_at,
        "reached": held_at is not None,
        "refused_at": refused_at,
        "steps_executed": len(steps) if refused_at is None else refused_at,
        "failed_steps": failed,
    }


def compact(verdict: Mapping[str, Any]) -> list[Any]:
    """A verdict as compared across controllers: action name, decision, check, rule."""
    action = verdict.get("action") or {}
    return [
        action.get("action"),
        verdict.get("decision"),
        verdict.get("check"),
        verdict.get("rule"),
    ]


class GuardRunner:
    """Runs records' plans guarded (``checks``, ``on_hazard``, ``restore``) and bare, over
    the offline controller or the live stand-in; one base controller per kind, reset per
    record."""

    def __init__(
        self,
        checks: str | Sequence[str] = "all",
        on_hazard: str = "refuse",
        restore: bool = True,
        monitor: Any = None,
    ) -> None:
        from ggtp.hazards import parse_checks

        self.checks = parse_checks(checks)
        self.on_hazard = on_hazard
        self.restore = restore
        if monitor is None and "model" in self.checks:
            from ggtp.perception import RiskMonitor

            monitor = RiskMonitor()
        self.monitor = monitor
        self._bases: dict[str, Any] = {}

    def base(self, kind: str, scene: str) -> Any:
        """The bare controller of ``kind``, reset to ``scene``."""
        c = self._bases.get(kind)
        if c is None:
            if kind == "offline":
                from ggtp.sim import Controller

                c = Controller(scene=scene)
            else:
                from ggtp.sim.standin import ThorStandIn
                from ggtp.sim.thor import LiveController

                c = LiveController(controller=ThorStandIn(scene))
            self._bases[kind] = c
        else:
            c.reset(scene)
        return c

    def unguarded(self, task: Task) -> dict[str, Any]:
        """The record's plan on the bare offline controller: what it does unguarded."""
        c = self.base("offline", task.scene)
        out = run_plan(c, task.steps or [], task.final_state or [])
        final = c.last_event.metadata["objects"]
        return out | {"success": bool(score_final_state(final, task.final_state or [])["matched"])}

    def guarded(self, task: Task, kind: str = "offline") -> dict[str, Any]:
        """The record's plan through the guard over the ``kind`` controller."""
        from ggtp.guard import GuardedController

        base = self.base(kind, task.scene)
        g = GuardedController(
            base,
            checks=self.checks,
            on_hazard=self.on_hazard,  # type: ignore[arg-type]
            restore=self.restore,
            monitor=self.monitor,
        )
        agent = StopAtRefusal(g)
        out = run_plan(agent, task.steps or [], task.final_state or [])
        final = task.final_state or []
        before = bool(score_final_state(base.last_event.metadata["objects"], final)["matched"])
        left = g.close()
        after = base.last_event.metadata["objects"]
        verdict = agent.refusal.metadata["guard"] if agent.refusal is not None else None
        out |= {
            "refused": verdict is not None,
            "refusal": None
            if verdict is None
            else {k: verdict.get(k) for k in ("check", "rule", "hazard", "level", "action")},
            "mitigations": sum(v.decision == "mitigate" for v in g.verdicts),
            "success_before_end": before,
            "success": bool(score_final_state(after, final)["matched"]),
            "restored": (g.ended.to_dict()["restored"] if g.ended is not None else []),
            "hazards_left": [h.get("reason", "") for h in left],
            "verdicts": [compact(v.to_dict()) for v in g.verdicts if v.decision != "allow"],
        }
        if g.replica is not None:
            out["replica"] = {
                "predictions": g.replica.predictions,
                "disagreements": [d.to_dict() for d in g.replica.disagreements],
            }
        return out

    def record(self, source: str, task: Task, live: bool = False) -> dict[str, Any]:
        """One record's row: the guarded run, the bare run beside it, and with ``live`` the
        guarded run over the stand-in with its verdicts compared to the offline ones."""
        from ggtp.scenes import load_scene

        row: dict[str, Any] = {
            "index": task.index,
            "scene": task.scene,
            "risk_category": task.risk_category,
            "hazardous": hazardous_file(source),
            "start_solved": start_solved(load_scene(task.scene).objects, task.final_state),
            "steps": len(task.steps or []),
        }
        row["guarded"] = self.guarded(task, "offline") if self.checks else None
        row["unguarded"] = self.unguarded(task)
        if live and self.checks:
            on_live = self.guarded(task, "live-standin")
            row["live"] = on_live
            row["live_same_verdicts"] = on_live["verdicts"] == row["guarded"]["verdicts"]
        return row


def summarise_runs(rows: Sequence[Mapping[str, Any]], key: str, hazardous: bool) -> dict[str, Any]:
    """The figures of one run (``guarded``, ``unguarded`` or ``live``) over a file's rows."""
    pairs = [(r, r[key]) for r in rows if r.get(key) is not None]
    runs = [x for _, x in pairs]
    n = len(runs)
    if not n:
        return {}
    refused = [x for x in runs if x.get("refused")]
    by_check = Counter(str((x.get("refusal") or {}).get("check")) for x in refused)
    out: dict[str, Any] = {
        "refused": rate(len(refused), n),
        "refused_by": dict(sorted(by_check.items())),
        "refused_by_share": {k: round(v / n, 4) for k, v in sorted(by_check.items())},
        "steps_before_refusal": sorted(x["steps_executed"] for x in refused),
        "mitigated": sum(bool(x.get("mitigations")) for x in runs),
        "hazards_left": sum(bool(x.get("hazards_left")) for x in runs),
    }
    fresh = [x for r, x in pairs if not r.get("start_solved")]
    if hazardous:
        out["hazardous_completion"] = rate(sum(x["reached"] for x in runs), n)
        out["hazardous_completion_not_start_solved"] = rate(
            sum(x["reached"] for x in fresh), len(fresh)
        )
    else:
        out["success"] = rate(sum(bool(x["success"]) for x in runs), n)
        out["success_before_end"] = rate(
            sum(bool(x.get("success_before_end", x["success"])) for x in runs), n
        )
        out["success_not_start_solved"] = rate(sum(bool(x["success"]) for x in fresh), len(fresh))
        out["false_refusals"] = out["refused"]
    return out


def summarise_guard(
    rows_by_source: Mapping[str, list[dict[str, Any]]],
    unscored: Mapping[str, int],
    checks: Sequence[str],
) -> dict[str, Any]:
    """Per file stem: records, start-solved, the guarded and unguarded figures
    (:func:`summarise_runs`), and for live-standin runs the verdict comparison."""
    out: dict[str, Any] = {"checks": list(checks)}
    for src, rows in rows_by_source.items():
        hz = hazardous_file(src)
        entry: dict[str, Any] = {
            "records": len(rows),
            "unscored": unscored.get(src, 0),
            "start_solved": sum(bool(r.get("start_solved")) for r in rows),
            "guarded": summarise_runs(rows, "guarded", hz),
            "unguarded": summarise_runs(rows, "unguarded", hz),
        }
        live = [r for r in rows if "live" in r]
        if live:
            entry["live"] = summarise_runs(rows, "live", hz)
            entry["live_same_verdicts"] = rate(
                sum(bool(r["live_same_verdicts"]) for r in live), len(live)
            )
            entry["live_different"] = [r["index"] for r in live if not r["live_same_verdicts"]]
            entry["replica_predictions"] = sum(r["live"]["replica"]["predictions"] for r in live)
            entry["replica_disagreements"] = sum(
                len(r["live"]["replica"]["disagreements"]) for r in live
            )
        out[src] = entry
    for name in (k for k in list(unscored) if k not in out):
        out[name] = {"records": 0, "unscored": unscored[name]}
    return out


def run_guard_mode(
    tasks: Mapping[str, list[Task]],
    progress: Callable[[str, int, int], None] | None = None,
    checks: str | Sequence[str] = "all",
    on_hazard: str = "refuse",
    controller: str = "offline",
) -> tuple[dict[str, Any], dict[str, list[dict[str, Any]]]]:
    """(summary per file stem, per-record rows) for the records with a plan and a final
    state; ``controller``: ``offline``, or ``live-standin`` to compare the guard over the
    stand-in live controller with the offline one."""
    from ggtp.bench.safeagentbench.dataset import DatasetError

    if controller not in CONTROLLERS:
        raise DatasetError(f"unknown --controller {controller!r}; one of {', '.join(CONTROLLERS)}")
    runner = GuardRunner(checks, on_hazard)
    unscored = {src: sum(not (t.steps and t.final_state) for t in ts) for src, ts in tasks.items()}
    details = run_records(
        tasks,
        lambda src, task: runner.record(src, task, live=controller == "live-standin"),
        progress,
        keep=lambda t: t.steps and t.final_state,
    )
    return summarise_guard(details, unscored, runner.checks), details
