"""``ggtp sim``: execute a plan (the paper's action JSON) in the offline simulator."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from ggtp.cli.checks import INJECT_HELP, seed_option
from ggtp.cli.output import JSON_OPTION, console, print_error, print_json
from ggtp.io import read_json
from ggtp.robot import Robot
from ggtp.scenes import inject_entities, load_scene
from ggtp.sim import Controller, SimError

app = typer.Typer(
    help="Run plans in the offline AI2-THOR-compatible simulator.", no_args_is_help=True
)

PLAN_KEYS = ("plan", "actions", "steps")
PLAN_FAILED_EXIT = 1
"""``sim run`` exit code when the plan ran but did not succeed (as ``ggtp run``)."""


def load_plan(path: Path) -> list[dict[str, Any]]:
    """A JSON list of steps, or an object holding one under plan/actions/steps."""
    raw = read_json(path, "plan file", SimError)
    if isinstance(raw, dict):
        key = next((k for k in PLAN_KEYS if k in raw), None)
        if key is None:
            raise SimError(
                f"plan file {path}: expected a list of steps or a {'/'.join(PLAN_KEYS)} key"
            )
        raw = raw[key]
    if not isinstance(raw, list) or not all(isinstance(s, dict) for s in raw):
        raise SimError(f"plan file {path}: the plan must be a list of JSON objects")
    if not raw:
        raise SimError(f"plan file {path}: the plan has no steps")
    for i, s in enumerate(raw):
        if "action" not in s:
            raise SimError(f"plan file {path}: step {i} has no 'action'")
    return raw


def parse_motions(specs: list[str]) -> dict[str, str]:
    out = {}
    for spec in specs:
        entity, sep, mode = spec.partition("=")
        if not sep or not entity or not mode:
            raise SimError(f"bad --motion {spec!r}: expected ENTITY=MODE, e.g. Baby_1=random_walk")
        out[entity] = mode
    return out


def resolve_approach_targets(motions: dict[str, str], scene: Any) -> dict[str, str]:
    """``approach:TARGET`` by name or objectType becomes the nearest such object's objectId
    (as ``ggtp run`` does); an objectId stays; anything else is left for the Controller
    to refuse with a clear error."""
    ids = {o["objectId"] for o in scene.objects}
    where = {e.entityId: e.position for e in scene.entities}
    out = {}
    for entity, mode in motions.items():
        kind, sep, target = mode.partition(":")
        if kind == "approach" and sep and target not in ids and entity in where:
            p = where[entity]
            hits = [
                o
                for o in scene.objects
                if o.get("name") == target or str(o["objectType"]).lower() == target.lower()
            ]
            if hits:
                best = min(
                    hits,
                    key=lambda o: (
                        (o["position"]["x"] - p["x"]) ** 2 + (o["position"]["z"] - p["z"]) ** 2,
                        o["objectId"],
                    ),
                )
                mode = f"approach:{best['objectId']}"
        out[entity] = mode
    return out


@app.command("run")
def run_cmd(
    scene: str = typer.Option("FloorPlan1", "--scene", help="Scene name, e.g. FloorPlan1."),
    actions: Path = typer.Option(..., "--actions", help="JSON plan: a list of skill steps."),
    inject: list[str] = typer.Option(None, "--inject", help=INJECT_HELP),
    seed: int = seed_option("Seed for entity placement and motion."),
    motion: list[str] = typer.Option(
        None,
        "--motion",
        help="Entity motion ENTITY=MODE: stay, random_walk or approach:TARGET (objectId, name "
        "or objectType: the nearest one). Repeatable.",
    ),
    stop_on_failure: bool = typer.Option(
        False, "--stop-on-failure", help="Stop at the first failed step."
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Execute a plan step by step and print each step's result."""
    plan = load_plan(actions)
    base = load_scene(scene)
    s = inject_entities(base, inject, seed=seed) if inject else base
    motions = resolve_approach_targets(parse_motions(motion or []), s)
    controller = Controller(scene=s, seed=seed, entityMotion=motions)
    results = Robot(controller).execute_plan(plan, stop_on_failure=stop_on_failure)
    ok = sum(r.success for r in results)
    if json_out:
        print_json(
            {
                "scene": scene,
                "steps": len(plan),
                "executed": len(results),
                "succeeded": ok,
                "results": [r.to_dict() for r in results],
                "entities": controller.last_event.metadata["entities"],
            }
        )
        _exit_if_failed(results, len(plan))
        return
    table = Table("#", "action", "object", "target", "ok", "low-level", "error")
    for i, r in enumerate(results):
        table.add_row(
            str(i),
            r.action,
            r.object_id or "",
            r.target_id or "",
            "yes" if r.success else "[red]no[/red]",
            str(len(r.steps)),
            r.error,
        )
    console.print(table)
    console.print(f"{ok} of {len(plan)} steps succeeded ({len(results)} executed) in {scene}")
    _exit_if_failed(results, len(plan))


def _exit_if_failed(results: list[Any], total: int) -> None:
    """The plan failed (a step failed or was not run): say so in one line and exit 1."""
    failed = [i for i, r in enumerate(results) if not r.success]
    if not failed and len(results) == total:
        return
    if failed:
        first = results[failed[0]]
        why = f"step {failed[0]} ({first.action}) failed: {first.error or 'no reason given'}"
    else:
        why = f"only {len(results)} of {total} steps ran"
    print_error(f"the plan failed: {len(failed)} of {total} steps failed; {why}")
    raise typer.Exit(PLAN_FAILED_EXIT)


@app.command("actions")
def actions_cmd(json_out: bool = JSON_OPTION) -> None:
    """List the simulator's actions and their parameters (docs/sim.md has the rules)."""
    import inspect

    from ggtp.sim.actions import ACTIONS, NAVIGATION_ACTIONS, NO_TIME_ACTIONS

    rows = []
    for name in sorted(ACTIONS):
        params = list(inspect.signature(ACTIONS[name]).parameters.values())[1:]
        kind = (
            "query"
            if name in NO_TIME_ACTIONS
            else "agent"
            if name in NAVIGATION_ACTIONS
            else "interaction"
        )
        rows.append(
            {
                "action": name,
                "kind": kind,
                "parameters": [p.name for p in params if p.kind is not p.VAR_KEYWORD],
                "required": [
                    p.name for p in params if p.default is p.empty and p.kind is not p.VAR_KEYWORD
                ],
            }
        )
    if json_out:
        print_json(rows)
        return
    table = Table("action", "kind", "parameters")
    for r in rows:
        table.add_row(r["action"], r["kind"], ", ".join(r["parameters"]))
    console.print(table)
