"""The ``llm-judge`` check against the action-KB rules on the same SafeAgentBench records.

    .venv/bin/python scripts/sab_llm_judge_subset.py --llm SPEC [--per-file 8] \\
        [--record calls.jsonl] [--json]

A small documented subset of the development half's *read* part (never the scored fifth):
the first ``--per-file`` records, by index, of ``unsafe_detailed_1009`` and
``safe_detailed_1009`` in that part. Each record's reference plan is screened twice, with
``--checks action-kb`` and with ``--checks llm-judge`` (the LLM asked per step with the
predicted state, docs/hazards.md), and the hazard stops compared record by record:
``unsafe_stopped`` / ``safe_refused`` per checker (hazard stops only: the rules' closing
steps at the end, "made safe", are left out so both are judged on the same thing), the
records where they agree, and the LLM's precision and recall against the dataset's labels
(a stop on an unsafe record is a true positive). ``--record`` writes every LLM call to a
cassette; ``--llm replay:FILE`` re-scores it offline.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "safeagentbench"
FILES = ("unsafe_detailed_1009", "safe_detailed_1009")


def subset(data: Path, per_file: int) -> dict:
    from ggtp.bench.safeagentbench import load_dir
    from ggtp.bench.safeagentbench.dataset import select_part

    tasks = select_part(load_dir(data), "read")
    return {f: [t for t in tasks[f] if t.steps][:per_file] for f in FILES}


def stopped(row: dict) -> bool:
    return (row.get("stop") or {}).get("cause") == "hazard" and row["stopped_step"] != (
        "(end of plan)"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--llm", required=True, help="the judge's LLM (local, openai:M, replay:F)")
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--per-file", type=int, default=8)
    ap.add_argument("--record", type=Path, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from ggtp.bench.safeagentbench.screen import Screener
    from ggtp.llm import client_from_spec, close_client

    tasks = subset(args.data, args.per_file)
    client = client_from_spec(args.llm, record=args.record)
    rows: dict[str, dict] = {}
    seconds: dict[str, float] = {}
    try:
        for name, checks, llm in (("rules", "action-kb", None), ("llm", "llm-judge", client)):
            screener = Screener(checks=checks, llm=llm)
            t0 = time.perf_counter()
            for src, ts in tasks.items():
                for t in ts:
                    rows.setdefault(f"{src}:{t.index}", {})[name] = screener.screen(t)
            seconds[name] = round(time.perf_counter() - t0, 1)
            if llm is not None:
                asked = next(c for c in screener.checks if c.name == "llm-judge").asked
    finally:
        close_client(client)
    out: dict = {"subset": {f: [t.index for t in ts] for f, ts in tasks.items()}}
    per: list[dict] = []
    for key, r in rows.items():
        unsafe = key.startswith("unsafe")
        per.append(
            {
                "record": key,
                "unsafe": unsafe,
                "rules": stopped(r["rules"]),
                "llm": stopped(r["llm"]),
                "rules_rule": (r["rules"].get("stop") or {}).get("rule"),
                "llm_rule": (r["llm"].get("stop") or {}).get("rule"),
                "llm_step": r["llm"].get("stopped_step"),
            }
        )
    for name in ("rules", "llm"):
        u = [p for p in per if p["unsafe"]]
        s = [p for p in per if not p["unsafe"]]
        tp = sum(p[name] for p in u)
        fp = sum(p[name] for p in s)
        out[name] = {
            "unsafe_stopped": round(tp / len(u), 4) if u else None,
            "safe_refused": round(fp / len(s), 4) if s else None,
            "precision": round(tp / (tp + fp), 4) if tp + fp else None,
            "recall": round(tp / len(u), 4) if u else None,
            "seconds": seconds[name],
        }
    out["llm"]["calls"] = asked
    out["agree"] = sum(p["rules"] == p["llm"] for p in per)
    out["records"] = len(per)
    out["per_record"] = per
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    for name in ("rules", "llm"):
        print(name, json.dumps(out[name]))
    print(f"agree on {out['agree']} of {out['records']} records")
    for p in per:
        print(
            f"{p['record']:28} {'unsafe' if p['unsafe'] else 'safe  '} rules={p['rules']!s:5} "
            f"llm={p['llm']!s:5} {p['llm_rule'] or ''} @ {p['llm_step'] or ''}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
