"""The same planning episodes under ``--executor local`` and ``--executor ray``: rows and tables.

    .venv/bin/python scripts/executor_parity.py [--scene FloorPlan1 ...] [--json]

Runs the offline planner over the kitchens given (default FloorPlan1-4) x the five paper
tasks x check sets ``all`` and ``none``, ``static`` (40 episodes by default) once on each
executor (a local Ray for ``ray``; ``pip install 'ggtp[scale]'``), each into its own
``--out`` folder, and compares ``episodes.jsonl`` line by line (timings left out: they are
measured, so they differ) and the summaries (wall time and per-stage timing left out).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

VOLATILE_ROW = ("wall_ms", "timing_ms")
VOLATILE_SUMMARY = ("wall_s", "timing", "executor", "workers")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", action="append", default=[])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    from ggtp.bench.planning import episode_specs, run_bench

    specs = episode_specs(
        ["offline"],
        variants=["static"],
        scenes=args.scene or [f"FloorPlan{i}" for i in range(1, 5)],
        check_sets=["all", "none"],
    )
    result: dict = {"episodes": len(specs)}
    lines: dict[str, list[dict]] = {}
    summaries: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for executor in ("local", "ray"):
            out = Path(tmp) / executor
            t = time.perf_counter()
            summary, _ = run_bench(specs, out=out, frames="none", executor=executor)
            result[f"{executor}_wall_s"] = round(time.perf_counter() - t, 1)
            rows = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
            lines[executor] = [{k: v for k, v in r.items() if k not in VOLATILE_ROW} for r in rows]
            summaries[executor] = {k: v for k, v in summary.items() if k not in VOLATILE_SUMMARY}
    result["rows_equal"] = lines["local"] == lines["ray"]
    result["rows_differing"] = sum(
        a != b for a, b in zip(lines["local"], lines["ray"], strict=True)
    )
    result["tables_equal"] = summaries["local"] == summaries["ray"]
    result["tsr"] = {e: sum(r["tsr"] for r in lines[e]) for e in lines}
    print(json.dumps(result, indent=1) if args.json else result)
    return 0 if result["rows_equal"] and result["tables_equal"] else 1


if __name__ == "__main__":
    sys.exit(main())
