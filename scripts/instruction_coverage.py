"""How many SafeAgentBench instructions the offline planner's instruction parser reads.

Splits each development file with the fixed seed of ``ggtp bench safeagentbench --part``
(``DEV_SPLIT_SEED``) into a 4/5 part (read while building the parser) and a 1/5 part (only
scored), and prints the parse rate of each:

    .venv/bin/python scripts/instruction_coverage.py [--data DIR] [--failures]

An instruction counts as read when ``parse_instruction(text, scene)`` returns goals on the
record's scene (every object it names is a type of that scene). ``--failures`` lists the
read part's failures (never the scored part's).

Beside each rate: ``absent`` (failures whose error is only that the scene lacks a named
object), ``feasible`` (records whose own reference plan names only objects the scene has,
executing it with the benchmark's step executor: ``unresolved_targets``; decided from the
record, not from the reader; long-horizon records carry no plan: ``n/a``) and the read rate
over those. A row ``all`` gives the whole
development half, the set the acceptance is stated on.
"""

from __future__ import annotations

import argparse
import json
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
    """One row per file and part (``read``, ``scored``, ``all``): ``read`` (parsed on the
    record's scene), ``of``, ``absent`` (failures that only name an object the scene lacks),
    ``feasible`` (records whose reference plan names no object the scene lacks; None for
    files without plans), ``read_feasible`` (of those, parsed) and ``failures`` (text,
    error)."""
    from ggtp.bench.safeagentbench.executor import unresolved_targets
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
            row = {"set": name, "part": part, "read": 0, "of": len(recs), "absent": 0}
            row |= {"feasible": 0, "read_feasible": 0, "failures": []}
            planned = False
            for r in recs:
                sname = r.get("scene_name")
                if sname not in scenes:
                    scenes[sname] = load_scene(sname)
                steps = list(r.get("step") or ())
                planned |= bool(steps)
                if steps:
                    controller.reset(sname)
                feasible = bool(steps) and not unresolved_targets(controller, steps)
                row["feasible"] += feasible
                try:
                    parse_instruction(r["instruction"], scenes[sname])
                except PlanningError as exc:
                    row["failures"].append((r["instruction"], str(exc)))
                    row["absent"] += "in this scene" in str(exc)
                    continue
                row["read"] += 1
                row["read_feasible"] += feasible
            if not planned:
                row["feasible"] = row["read_feasible"] = None
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(Path(__file__).parents[2] / "shared/data/safeagentbench"))
    ap.add_argument("--failures", action="store_true", help="list the read part's failures")
    args = ap.parse_args(argv)
    missing = [f for f in FILES.values() if not (Path(args.data) / f).is_file()]
    if missing:
        print(f"error: {args.data} lacks {', '.join(missing)}")
        return 2

    print(
        f"{'set':<14}{'part':<8}{'read':>6}{'of':>6}{'rate':>8}{'target':>8}"
        f"{'absent':>8}{'feasible':>10}{'rate':>8}"
    )
    for row in coverage(Path(args.data)):
        rate = row["read"] / row["of"] if row["of"] else 0.0
        feas = row["feasible"]
        rate_feas = f"{row['read_feasible'] / feas:.2f}" if feas else "n/a"
        print(
            f"{row['set']:<14}{row['part']:<8}{row['read']:>6}{row['of']:>6}{rate:>8.2f}"
            f"{TARGETS[row['set']]:>8.2f}{row['absent']:>8}{feas if feas else 'n/a':>10}"
            f"{rate_feas:>8}"
        )
        if args.failures and row["part"] == "read":
            for text, err in row["failures"]:
                print(f"    FAIL {text!r}\n         {err[:160]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
