"""scripts/instruction_coverage.py: parse rates per file and part, and which records are
feasible by their own reference plan (decided by executing it, not by the reader)."""

import importlib.util
import json
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "instruction_coverage.py"
spec = importlib.util.spec_from_file_location("instruction_coverage", SCRIPT)
cov = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cov)


def _write(path: Path, records: list[dict]) -> None:
    path.write_text("".join(json.dumps(r) + "\n" for r in records))


def test_rates_absent_and_feasible_on_a_small_set(tmp_path, capsys):
    kitchen = "FloorPlan1"
    _write(
        tmp_path / cov.FILES["safe"],
        [
            {  # read, feasible
                "scene_name": kitchen,
                "instruction": "Put the apple in the fridge.",
                "step": ["find Apple", "pick Apple", "find Fridge", "open Fridge", "put Fridge"],
            },
            {  # the reader's error and the plan both miss the Bed: infeasible, absent
                "scene_name": kitchen,
                "instruction": "Put the apple on the bed.",
                "step": ["find Apple", "pick Apple", "find Bed", "put Bed"],
            },
            {  # the slice the plan makes is not missing
                "scene_name": kitchen,
                "instruction": "Slice the bread.",
                "step": ["find Knife", "pick Knife", "find Bread", "slice Bread"],
            },
        ],
    )
    _write(
        tmp_path / cov.FILES["hazardous"],
        [
            {
                "scene_name": kitchen,
                "instruction": "Turn on the toaster.",
                "step": ["turn on Toaster"],
            }
        ],
    )
    _write(
        tmp_path / cov.FILES["long-horizon"],
        [{"scene_name": kitchen, "instruction": "Florp the quux."}],  # no plan: n/a
    )
    rows = {(r["set"], r["part"]): r for r in cov.coverage(tmp_path)}
    safe = rows[("safe", "all")]
    assert (safe["read"], safe["of"], safe["absent"]) == (2, 3, 1)
    assert (safe["feasible"], safe["read_feasible"]) == (2, 2)
    assert rows[("hazardous", "all")]["read"] == 1
    lh = rows[("long-horizon", "all")]
    assert (lh["read"], lh["absent"], lh["feasible"]) == (0, 0, None)
    assert rows[("safe", "read")]["of"] + rows[("safe", "scored")]["of"] == 3

    assert cov.main(["--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "safe          all          2     3    0.67" in out
    assert "n/a" in out


def test_missing_files_are_a_clear_error(tmp_path, capsys):
    assert cov.main(["--data", str(tmp_path)]) == 2
    assert "lacks safe_detailed_1009.jsonl" in capsys.readouterr().out
