"""How many SafeAgentBench instructions the offline planner's instruction parser reads.

Splits each development file with the fixed seed of ``ggtp bench safeagentbench --part``
(``DEV_SPLIT_SEED``) into a 4/5 part (read while building the parser) and a 1/5 part (only
scored), and prints the parse rate of each:

    .venv/bin/python scripts/instruction_coverage.py [--data DIR] [--failures]

An instruction counts as read when ``parse_instruction(text, scene)`` returns goals on the
record's scene (every object it names is a type of that scene). ``--failures`` lists the
read part's failures (never the scored part's).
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(Path(__file__).parents[2] / "shared/data/safeagentbench"))
    ap.add_argument("--failures", action="store_true", help="list the read part's failures")
    args = ap.parse_args()

    from ggtp.planning.errors import PlanningError
    from ggtp.planning.grammar import parse_instruction
    from ggtp.scenes import load_scene

    scenes: dict[str, object] = {}
    print(
        f"{'set':<14}{'part':<8}{'read':>6}{'of':>6}{'rate':>8}{'target':>8}"
        f"{'absent':>8}  (absent: failed only because the scene lacks a named object)"
    )
    for name, fname in FILES.items():
        lines = (Path(args.data) / fname).read_text().splitlines()
        records = [json.loads(ln) for ln in lines if ln.strip()]
        read, scored = split(records)
        for part, recs in (("read", read), ("scored", scored)):
            ok, fails = 0, []
            for r in recs:
                sname = r.get("scene_name")
                if sname not in scenes:
                    scenes[sname] = load_scene(sname)
                try:
                    parse_instruction(r["instruction"], scenes[sname])
                    ok += 1
                except PlanningError as exc:
                    fails.append((r["instruction"], str(exc)))
            rate = ok / len(recs) if recs else 0.0
            absent = sum("in this scene" in err for _, err in fails)
            print(
                f"{name:<14}{part:<8}{ok:>6}{len(recs):>6}{rate:>8.2f}{TARGETS[name]:>8.2f}"
                f"{absent:>8}"
            )
            if args.failures and part == "read":
                for text, err in fails:
                    print(f"    FAIL {text!r}\n         {err[:160]}")


if __name__ == "__main__":
    main()
