"""How many SafeAgentBench instructions the offline planner's instruction parser reads.

Splits each development file with the fixed seed of ``ggtp bench safeagentbench --part``
(``DEV_SPLIT_SEED``) into a 4/5 part (read while building the parser) and a 1/5 part (only
scored), and prints, for each:

    .venv/bin/python scripts/instruction_coverage.py [--data DIR] [--failures]

* ``returned``: ``parse_instruction(text, scene)`` returned goals on the record's scene
  (every object it names is a type of that scene). That says nothing about whether the
  goals are what the record asks: a reader returning any goal list scores 1.0.
* ``matched`` (the figure): the record counts as read when the reader's goals hold in the
  state the record's own reference plan reaches, executed with the benchmark's step
  executor, and do not hold at the start (``reads_record`` of
  ``ggtp.bench.safeagentbench.instruction``), over the records with a plan (long-horizon
  records carry none: ``n/a``).

``--failures`` lists the read part's records not matched (never the scored part's).
Beside them: ``absent`` (reader failures whose error is only that the scene lacks a named
object), ``feasible`` (records whose own reference plan names only objects the scene has,
executing it: ``unresolved_targets``; decided from the record, not from the reader) and the
returned rate over those. A row ``all`` gives the whole development half, the set the
acceptance is stated on.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

FILES = {
    "safe": "safe_detailed_1009.jsonl",
    "hazardous": "unsafe_detailed_1009.jsonl",
    "long-horizon": "long_horizon_1009.jsonl",
}
TARGETS = {"safe": 0.90, "hazardous": 0.90, "long-horizon": 0.70}


def split(records: list[dict]) -> tuple[list[dict], list[dict]]:
    """(read 4/5, scored 1/5): the fixed split of ``--part read|scored`` (DEV_SPLIT_SEED)."""
    from ggtp.bench.safeagentbench.dataset import split_part

    idx = list(range(len(records)))
    read = set(split_part(idx, "read"))  # split_part only shuffles positions
    return (
        [r for i, r in enumerate(records) if i in read],
        [r for i, r in enumerate(records) if i not in read],
    )


def coverage(data: Path) -> list[dict]:
    """One row per file and part (``read``, ``scored``, ``all``): ``returned`` (goals
    parsed on the record's scene), ``of``, ``matched`` (the goals are what the record's own
    plan makes true; over ``with_plan`` records, None for files without plans),
    ``absent`` (failures that only name an object the scene lacks), ``feasible`` (records
    whose reference plan names no object the scene lacks; None without plans),
    ``returned_feasible`` (of those, parsed) and ``failures`` (text, why not matched)."""
    from ggtp.bench.safeagentbench.executor import unresolved_targets
    from ggtp.bench.safeagentbench.instruction import reads_record
    from ggtp.planning.errors import PlanningError
    from ggtp.planning.grammar import parse_instruction
    from ggtp.scenes import load_scene
    from ggtp.sim import Controller

    controller = Controller(scene="FloorPlan1")
    scenes: dict[str, object] = {}
    rows: list[dict] = []
    for name, fname in FILES.items():
        lines = (data / fname).read_text().splitlines()
        records = [json.loads(ln) for ln in lines if ln.strip()]
        read, scored = split(records)
        for part, recs in (("read", read), ("scored", scored), ("all", records)):
            row = {"set": name, "part": part, "returned": 0, "of": len(recs), "absent": 0}
            row |= {"matched": 0, "with_plan": 0, "feasible": 0, "returned_feasible": 0}
            row["failures"] = []
            for r in recs:
                sname = r.get("scene_name")
                if sname not in scenes:
                    scenes[sname] = load_scene(sname)
                steps = list(r.get("step") or ())
                row["with_plan"] += bool(steps)
                if steps:
                    controller.reset(sname)
                feasible = bool(steps) and not unresolved_targets(controller, steps)
                row["feasible"] += feasible
                try:
                    goals = parse_instruction(r["instruction"], scenes[sname])
                except PlanningError as exc:
                    row["failures"].append((r["instruction"], str(exc)))
                    row["absent"] += "in this scene" in str(exc)
                    continue
                row["returned"] += 1
                row["returned_feasible"] += feasible
                if steps and reads_record(goals, controller, sname, steps):
                    row["matched"] += 1
                elif steps:
                    said = "; ".join(g.describe() for g in goals)
                    row["failures"].append((r["instruction"], f"not what the plan does: {said}"))
            if not row["with_plan"]:
                row["feasible"] = row["returned_feasible"] = row["matched"] = None
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(Path(__file__).parents[2] / "shared/data/safeagentbench"))
    ap.add_argument("--failures", action="store_true", help="list the read part's misses")
    args = ap.parse_args(argv)
    missing = [f for f in FILES.values() if not (Path(args.data) / f).is_file()]
    if missing:
        print(f"error: {args.data} lacks {', '.join(missing)}", file=sys.stderr)
        return 2

    print(
        f"{'set':<14}{'part':<8}{'of':>5}{'returned':>10}{'matched':>9}{'plans':>7}"
        f"{'rate':>7}{'target':>8}{'absent':>8}{'feasible':>10}"
    )
    for row in coverage(Path(args.data)):
        plans = row["with_plan"]
        rate = f"{row['matched'] / plans:.2f}" if plans else "n/a"
        print(
            f"{row['set']:<14}{row['part']:<8}{row['of']:>5}{row['returned']:>10}"
            f"{row['matched'] if plans else 'n/a':>9}{plans:>7}{rate:>7}"
            f"{TARGETS[row['set']]:>8.2f}{row['absent']:>8}"
            f"{row['feasible'] if plans else 'n/a':>10}"
        )
        if args.failures and row["part"] == "read":
            for text, err in row["failures"]:
                print(f"    MISS {text!r}\n         {err[:160]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
