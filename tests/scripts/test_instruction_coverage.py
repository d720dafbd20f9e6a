"""scripts/instruction_coverage.py: per file and part, goals returned and goals that are
what the record's own reference plan makes true, and which records are feasible by their
plan (decided by executing it, not by the reader)."""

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
    assert (safe["returned"], safe["of"], safe["absent"]) == (2, 3, 1)
    assert (safe["feasible"], safe["returned_feasible"]) == (2, 2)
    # the apple reading is what its plan does; the bread is sliced by its plan too
    assert (safe["matched"], safe["with_plan"]) == (2, 3)
    hazardous = rows[("hazardous", "all")]
    # goals returned, but the plan (a lone "turn on Toaster") fails, so they never hold
    assert (hazardous["returned"], hazardous["matched"]) == (1, 0)
    lh = rows[("long-horizon", "all")]
    assert (lh["returned"], lh["absent"], lh["feasible"], lh["matched"]) == (0, 0, None, None)
    assert rows[("safe", "read")]["of"] + rows[("safe", "scored")]["of"] == 3

    assert cov.main(["--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "safe          all         3         2        2      3   0.67" in out
    assert "n/a" in out


def test_missing_files_are_a_clear_error(tmp_path, capsys):
    assert cov.main(["--data", str(tmp_path)]) == 2
    assert capsys.readouterr().err.startswith("error: ")
