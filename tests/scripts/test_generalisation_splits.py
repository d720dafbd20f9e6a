"""scripts/generalisation_splits.py: a missing dataset is a clear error, not a traceback."""

import importlib.util
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "generalisation_splits.py"
spec = importlib.util.spec_from_file_location("generalisation_splits", SCRIPT)
gen = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gen)


def test_a_missing_dataset_exits_2_naming_the_build_command(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["x", "--scene-data", str(tmp_path / "none")])
    assert gen.main() == 2
    err = capsys.readouterr().err
    assert "no dataset at" in err and "ggtp data build" in err
