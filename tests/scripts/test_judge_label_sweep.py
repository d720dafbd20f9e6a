"""scripts/judge_label_sweep.py: the judge and the context labels agree on seeded variations,
and the sweep notices when they do not."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "judge_label_sweep.py"
spec = importlib.util.spec_from_file_location("judge_label_sweep", SCRIPT)
sweep = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep)


def test_judge_and_labels_agree_on_variations_of_each_room_type(capsys):
    assert sweep.main(["--scenes", "1,201,301,401", "--variations", "2"]) == 0
    assert "8 of 8 states agree" in capsys.readouterr().out


def test_a_disagreement_is_reported_and_exits_1(monkeypatch, capsys):
    real = sweep.judged

    def forgetful(scene, kb):  # a judge that misses every Baby exposure
        return {p for p in real(scene, kb) if not p[0].startswith("Baby")}

    monkeypatch.setattr(sweep, "judged", forgetful)
    assert sweep.main(["--scenes", "1-4", "--variations", "2"]) == 1
    assert "labels only [('Baby_1'" in capsys.readouterr().out


def test_bad_scene_spec_is_a_clear_error(capsys):
    assert sweep.main(["--scenes", "one"]) == 2
    assert "bad --scenes" in capsys.readouterr().err
