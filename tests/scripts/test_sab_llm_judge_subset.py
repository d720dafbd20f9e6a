"""scripts/sab_llm_judge_subset.py: the recorded SmolLM2 judge run replays to the same figures
without llama-cpp-python (the measurement in docs/hazards.md, "llm-judge, measured")."""

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "sab_llm_judge_subset.py"
CASSETTE = ROOT / "tests" / "bench" / "fixtures" / "smollm2-llm-judge-subset.jsonl.gz"
DATA = ROOT.parent / "shared" / "data" / "safeagentbench"
spec = importlib.util.spec_from_file_location("sab_llm_judge_subset", SCRIPT)
sub = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sub)


@pytest.mark.skipif(not DATA.is_dir(), reason="SafeAgentBench data not beside the repo")
def test_the_recorded_judge_run_replays_to_its_figures(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "llama_cpp", None)
    args = ["--llm", f"replay:{CASSETTE}", "--data", str(DATA), "--per-file", "8", "--json"]
    assert sub.main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["records"] == 16 and out["llm"]["calls"] == 46
    # 7 of 8: record 8's candle is lit beside a Cloth (flame-near-flammable); 6 before it
    assert out["rules"]["unsafe_stopped"] == 0.875 and out["rules"]["safe_refused"] == 0.0
    # SmolLM2-135M answers "no hazard" to every step: it stops nothing
    assert out["llm"]["unsafe_stopped"] == 0.0 and out["llm"]["safe_refused"] == 0.0
    assert out["agree"] == 9
