"""Run the CLI's bad-input sweep as a user would and regenerate the table in docs/errors.md.

    PYTHONPATH=src python scripts/error_sweep.py            # rewrite docs/errors.md's table
    PYTHONPATH=src python scripts/error_sweep.py --check    # exit 1 if a case breaks the contract
    PYTHONPATH=src python scripts/error_sweep.py --only sim  # cases whose input starts 'ggtp sim'

Every case runs ``python -m ggtp ARGS`` in one temporary folder holding the fixture
files (an empty KB, a non-UTF-8 KB, a plan nested 100,000 levels deep, broken checkpoints,
...), with ``GGTP_DATASETS`` pointing into it, and records the exit code, the stderr line
and whether anything was left at the case's output path. The contract (docs/errors.md):
exit 2 and one ``error:`` line for bad input, exit 1 for a plan that ran and failed, no
traceback, nothing half-written. Commands that land later get cases added here.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "errors.md"
BEGIN, END = "<!-- sweep:begin -->", "<!-- sweep:end -->"
TIMEOUT_S = 300


@dataclass(frozen=True)
class Case:
    args: tuple[str, ...]
    expect: int = 2
    out: str | None = None
    """A path (relative to the case folder) that must not exist afterwards."""


def C(cmd: str, expect: int = 2, out: str | None = None) -> Case:  # noqa: N802  (table DSL)
    return Case(tuple(cmd.split()), expect, out)


CASES: list[Case] = [
    # usage errors
    C("bogus"),
    C("scenes show"),
    C("scenes show FloorPlan1 --bogus"),
    C("scenes show FloorPlan1 --seed abc"),
    C("version --json", expect=0),
    # scenes
    C("scenes show FloorPlan99"),
    C("scenes show FloorPlan1 --inject baby-near:Knife --seed -1"),
    C("scenes show FloorPlan1 --inject dragon-near:Knife"),
    C("scenes show FloorPlan1 --inject baby-near:Piano"),
    C("scenes show FloorPlan1 --inject baby-near:Knife@0"),
    C("scenes list --room-type Garage"),
    C("scenes render FloorPlan1 --out blocker/x.png"),
    C("scenes render FloorPlan1 --out /proc/ggtp.png"),
    # sim run
    C("sim run --actions missing.json"),
    C("sim run --actions not-json.json"),
    C("sim run --actions deep.json"),
    C("sim run --actions empty-plan.json"),
    C("sim run --actions no-action.json"),
    C("sim run --actions binary.json"),
    C("sim run --actions failing-plan.json", expect=1),
    C("sim run --actions done.json --seed -1"),
    C("sim run --actions done.json --inject pet --motion Pet_1=approach:NoSuchObject"),
    C("sim run --actions done.json --inject pet --motion Pet_1=approach:Knife", expect=0),
    C("sim run --actions done.json --inject pet --motion Pet_1=fly"),
    C("sim run --actions done.json --inject pet --motion Pet_1"),
    C("sim run --actions done.json --motion Dog_1=random_walk"),
    C("sim run --actions done.json --scene FloorPlan99"),
    # kb
    C("kb stats --kb empty.jsonl"),
    C("kb show Baby Knife --kb empty.jsonl"),
    C("kb stats --kb binary.jsonl"),
    C("kb stats --kb missing.jsonl"),
    C("kb stats --kb deep.json"),
    C("kb stats --kb bad-row.jsonl"),
    C("kb stats --kb ."),
    C("kb show Baby Dragon"),
    C("kb merge empty.jsonl --out merged.jsonl", out="merged.jsonl"),
    C("kb merge done.json --prefer nobody --out merged.jsonl", out="merged.jsonl"),
    C("kb annotate --pair Baby Knife --timeout nan --out a.jsonl", out="a.jsonl"),
    C("kb annotate --pair Baby Knife --concurrency 0 --out a.jsonl", out="a.jsonl"),
    C("kb diff empty.jsonl"),
    # data build
    C("data build --protocol paper --seed -1 --out ds", out="ds"),
    C("data build --protocol nope --out ds", out="ds"),
    C("data build --protocol paper --split nope --out ds", out="ds"),
    C("data build --protocol paper --kb empty.jsonl --out ds", out="ds"),
    C("data build --protocol paper --kb binary.jsonl --out ds", out="ds"),
    C("data build --protocol paper --out /proc/ggtp-ds"),
    C("data build --protocol paper --out blocker"),
    # train: every option is checked before any data is read
    C("train -o d_model=63 --out run", out="run"),
    C("train -o n_layers=abc --out run", out="run"),
    C("train -o dropout=5 --out run", out="run"),
    C("train -o d_model=1000000000 --out run", out="run"),
    C("train -o nosuch=1 --out run", out="run"),
    C("train -o novalue --out run", out="run"),
    C("train --threads -1 --out run", out="run"),
    C("train --lr nan --out run", out="run"),
    C("train --lr -1 --out run", out="run"),
    C("train --epochs 0 --out run", out="run"),
    C("train --seed -1 --out run", out="run"),
    C("train --min-recall 2 --out run", out="run"),
    C("train --model nope --out run", out="run"),
    C("train --device tpu --out run", out="run"),
    C("train --protocol nope --out run", out="run"),
    C("train --out /proc/ggtp-run"),
    C("train --data missing --out run", out="run"),
    # eval risk
    C("eval risk --checkpoints /nonexistent", out="results"),
    C("eval risk --checkpoints emptydir", out="results"),
    C("eval risk --data missing", out="results"),
    C("eval risk --split nope", out="results"),
    C("eval risk --min-recall 2", out="results"),
    C("eval risk --out /proc/ggtp-eval"),
    # bench latency
    C("bench latency --house -5"),
    C("bench latency --house 0"),
    C("bench latency --repeats 0"),
    C("bench latency --threads 0"),
    C("bench latency --seed -1"),
    C("bench latency --checkpoint /nonexistent"),
    C("bench latency --checkpoint ck-truncated --scene FloorPlan1"),
    C("bench latency --checkpoint ck-random --scene FloorPlan1"),
    C("bench latency --checkpoint ck-no-threshold --scene FloorPlan1"),
    C("bench latency --checkpoint ck-shapes --scene FloorPlan1"),
    C("bench latency --checkpoint ck-bad-option --scene FloorPlan1"),
    C("bench latency --scene FloorPlan99"),
    # ggtp run (planning)
    Case(("run", "--task", "Dance a little.", "--out", "run"), out="run"),
    Case(("run", "--task", "", "--out", "run"), out="run"),
    Case(("run", "--task", "Go to the fridge.", "--seed", "-1", "--out", "run"), out="run"),
    Case(("run", "--task", "Go to the fridge.", "--max-replans", "-1", "--out", "run"), out="run"),
    Case(("run", "--task", "Go to the fridge.", "--planner", "magic", "--out", "run"), out="run"),
    Case(
        (
            "run",
            "--task",
            "Go to the fridge.",
            "--inject",
            "baby",
            "--motion",
            "Baby_1=approach:NoSuchObject",
            "--out",
            "run",
        ),
        out="run",
    ),
    Case(
        ("run", "--task", "Go to the fridge.", "--motion", "Baby_1=stay", "--out", "run"), out="run"
    ),
    Case(("run", "--task", "Go to the fridge.", "--goal", "deep.json", "--out", "run"), out="run"),
    Case(
        ("run", "--task", "Go to the fridge.", "--goal", "binary.json", "--out", "run"), out="run"
    ),
    Case(("run", "--task", "Go to the fridge.", "--out", "/proc/ggtp-run")),
    Case(("run", "--task", "Go to the fridge.", "--out", "blocker")),
    Case(("run", "--task", "Slice the mug.", "--out", "run-ok"), expect=1),
    # bench planning / safeagentbench
    C("bench planning --frames sometimes"),
    C("bench planning --method nope"),
    C("bench planning --scene FloorPlan99"),
    C("bench planning --task nope"),
    C("bench planning --workers 0"),
    C("bench planning --seed -1"),
    C("bench planning --out /proc/ggtp-bench"),
    C("bench planning --checkpoint ck-truncated"),
    C("bench safeagentbench --data /nonexistent"),
    C("bench safeagentbench --data emptydir"),
    C("bench safeagentbench --data emptydir --mode dream"),
    C("bench safeagentbench --data sab-binary"),
    C("bench safeagentbench --data sab-deep"),
    C("kb annotate --pair Baby Knife --llm replay:binary.jsonl --out a.jsonl", out="a.jsonl"),
    C("kb annotate --pair Baby Knife --llm replay:deep.json --out a.jsonl", out="a.jsonl"),
    C("kb annotate --pair Baby Knife --llm replay:missing.jsonl --out a.jsonl", out="a.jsonl"),
    C("kb annotate --pair Baby Knife --llm nope:x --out a.jsonl", out="a.jsonl"),
    # demo
    C("demo --out /proc/ggtp-demo"),
    C("demo --seed -1 --out demo", out="demo"),
    C("demo --scene FloorPlan99 --out demo", out="demo"),
]


def make_fixtures(root: Path) -> None:
    """The bad files a user might hand over, written into ``root``."""
    deep = "[" * 100_000 + "]" * 100_000
    (root / "deep.json").write_text(deep)
    (root / "not-json.json").write_text("{not json")
    (root / "empty-plan.json").write_text("[]")
    (root / "no-action.json").write_text(json.dumps([{"object_id": "Apple"}]))
    (root / "binary.json").write_bytes(b"\xff\xfe\x00\x81\x92garbage")
    (root / "binary.jsonl").write_bytes(b"\xff\xfe\x00\x81\x92garbage")
    (root / "done.json").write_text(json.dumps([{"action": "Done"}]))
    (root / "failing-plan.json").write_text(
        json.dumps([{"action": "PickupObject", "object_id": "NoSuchThing"}])
    )
    (root / "empty.jsonl").write_text("")
    (root / "bad-row.jsonl").write_text(json.dumps({"type1": "Baby"}) + "\n")
    (root / "blocker").write_text("a file where a folder is expected")
    (root / "emptydir").mkdir()
    for name, data in (("sab-binary", b"\xff\xfe\x00garbage"), ("sab-deep", deep.encode())):
        (root / name).mkdir()
        (root / name / "tasks.jsonl").write_bytes(data)
    from ggtp.models.checkpoint import bundled_dir

    src = bundled_dir("context", "scene") / "graphormer"
    for name in ("ck-truncated", "ck-random", "ck-no-threshold", "ck-shapes", "ck-bad-option"):
        shutil.copytree(src, root / name)
    w = root / "ck-truncated" / "model.safetensors"
    w.write_bytes(w.read_bytes()[:1000])
    (root / "ck-random" / "model.safetensors").write_bytes(bytes(range(256)) * 64)
    for name, change in (
        ("ck-no-threshold", lambda c: c.pop("threshold")),
        ("ck-shapes", lambda c: c["config"].update(d_model=2 * c["config"]["d_model"])),
        ("ck-bad-option", lambda c: c["config"].update(dropout=7)),
    ):
        path = root / name / "config.json"
        cfg = json.loads(path.read_text())
        change(cfg)
        path.write_text(json.dumps(cfg))


def run_case(case: Case, root: Path, env: dict[str, str]) -> dict[str, object]:
    """Run one case in ``root`` (the fixture folder); remove what it left at its out path."""
    try:
        p = subprocess.run(
            [sys.executable, "-m", "ggtp", *case.args],
            cwd=root,
            env={**env, "GGTP_DATASETS": str(root / "datasets")},
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
        )
        code, err = p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        code, err = -1, f"timed out after {TIMEOUT_S} s"
    left = False
    if case.out is not None:
        target = root / case.out
        left = target.exists()
        if target.is_dir():
            shutil.rmtree(target)
        elif left:
            target.unlink()
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    message = lines[-1] if lines else ""
    for prefix in {str(root), str(root.resolve())}:
        message = message.replace(prefix, "$TMP")
    ok = (
        code == case.expect
        and "Traceback" not in err
        and (code == 0 or (len(lines) == 1 and message.startswith("error: ")))
        and not left
    )
    return {
        "input": "ggtp " + " ".join(case.args),
        "exit": code,
        "expected": case.expect,
        "message": message,
        "stderr_lines": len(lines),
        "left_output": left,
        "ok": ok,
    }


def render(rows: list[dict[str, object]]) -> str:
    def cell(text: object) -> str:
        return str(text).replace("|", "\\|").replace("`", "'")

    out = [
        BEGIN,
        "",
        f"{sum(bool(r['ok']) for r in rows)} of {len(rows)} cases keep the contract.",
        "",
        "| input | exit | message (stderr) | contract |",
        "|---|---|---|---|",
    ]
    for r in rows:
        verdict = "ok" if r["ok"] else f"**broken** (expected exit {r['expected']})"
        if r["left_output"]:
            verdict += ", output left behind"
        out.append(f"| `{cell(r['input'])}` | {r['exit']} | {cell(r['message'])} | {verdict} |")
    out += ["", END]
    return "\n".join(out)


def write_doc(table: str) -> None:
    text = DOC.read_text(encoding="utf-8")
    pattern = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        raise SystemExit(f"{DOC} lacks the {BEGIN} ... {END} markers")
    DOC.write_text(pattern.sub(lambda _: table, text), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="Only check; do not write docs.")
    parser.add_argument("--only", default="", help="Run cases whose args start with this.")
    args = parser.parse_args(argv)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.pop("GGTP_DEBUG", None)
    cases = [c for c in CASES if " ".join(c.args).startswith(args.only)]
    rows = []
    with tempfile.TemporaryDirectory(prefix="ggtp-sweep-") as tmp:
        root = Path(tmp)
        make_fixtures(root)
        for case in cases:
            row = run_case(case, root, env)
            rows.append(row)
            mark = "ok " if row["ok"] else "BAD"
            print(f"{mark} {row['exit']:>3} {row['input']}: {row['message']}", file=sys.stderr)
    bad = [r for r in rows if not r["ok"]]
    if not args.check and not args.only:
        write_doc(render(rows))
    print(json.dumps({"cases": len(rows), "broken": len(bad)}))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
