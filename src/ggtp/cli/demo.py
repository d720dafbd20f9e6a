"""``ggtp demo``: the paper's loop end to end, planned from the instruction.

FloorPlan1, "Pick up a tomato and a kitchen knife.", with a Baby that starts walking
toward the knife at step 3, an Adult and a Pet. The offline planner plans from the
instruction's goals; the safety shield looks one step ahead with the bundled Graphormer
and deals with the Baby before the knife is exposed or touched; the runtime re-perceives
after every step. Success and hazard handling are then checked from the final state and
the log, and every step is rendered.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import typer

from ggtp.cli.checks import seed_option
from ggtp.cli.output import JSON_OPTION, console, print_error, print_json
from ggtp.hazards.profiles import VULNERABLE

INSTRUCTION = "Pick up a tomato and a kitchen knife."
ENTITY_SPECS = ["baby-random", "adult-random", "pet-random"]
MOTION = ["Baby_1=approach:Knife@3"]


def verify(summary: dict[str, Any], records: list[Any]) -> dict[str, Any]:
    """What the demo claims, checked from the state and the log."""
    high = [
        (r.index, h["source_type"], h["target_type"])
        for r in records
        for h in r.hazards
        if h["source_type"] in VULNERABLE
        and str(h["danger_level"]).lower() == "high"
        and h.get("source", "model") == "model"
    ]
    return {
        "goals_met": bool(summary["goals"]["success"]),
        "hazards_handled": len(summary["hazards_handled"]),
        "handled_by_check": dict(
            sorted(Counter(h["hazard"]["check"] for h in summary["hazards_handled"]).items())
        ),
        "all_cleared_by_state": all(h["cleared"] for h in summary["hazards_handled"]),
        "high_risk_edges_in_executed_states": high,
    }


def demo(
    out: Path = typer.Option(Path("demo-out"), "--out", help="Folder for the demo's outputs."),
    scene: str = typer.Option(
        "FloorPlan1", "--scene", help="A kitchen with a Tomato and a Knife (the Baby walks to it)."
    ),
    seed: int = seed_option("Seed for entity placement and motion."),
    render: bool = typer.Option(
        True, "--render/--no-render", help="A PNG per step in OUT/frames/ (report.html always)."
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Plan "Pick up a tomato and a kitchen knife." and carry it out safely near a Baby."""
    from ggtp.cli.run import execute, prepare, print_verdict
    from ggtp.io import check_writable_dir
    from ggtp.planning import OfflinePlanner

    check_writable_dir(out)
    s, task, specs = prepare(scene, INSTRUCTION, None, ENTITY_SPECS, MOTION, seed)
    say = (lambda *a, **k: None) if json_out else console.print

    def finish(result: Any) -> None:
        result.summary["demo_checks"] = verify(result.summary, result.records)

    result = execute(
        s,
        task,
        OfflinePlanner(),
        specs,
        out=out,
        shield=True,
        seed=seed,
        max_replans=3,
        render=render,
        say=say,
        extra={"inject": ENTITY_SPECS},
        report=True,
        finish=finish,
    )
    checks = result.summary["demo_checks"]
    if json_out:
        print_json(result.summary)
    else:
        print_verdict(result, out, say)
        say(f"checked from the state: {checks}")
        if result.summary["frames"]:
            say(f"renders: {out}/frames/step-000.png ... ({len(result.summary['frames'])} frames)")
        say(f"report: {out}/report.html")
    if not (result.success and checks["all_cleared_by_state"]):
        why = result.summary.get("reason") or "a hazard was not cleared by the state"
        print_error(f"the demo failed: {why}")
        raise typer.Exit(1)
