"""A real model's answers in CI: SmolLM2-135M-Instruct plans the tomato-and-knife task.

The cassette under ``tests/llm/fixtures/`` was recorded from the real model (its header
names the GGUF file and its SHA-256) with the command in docs/llm.md. Replaying it through
the whole pipeline (scene, injection, Graphormer notice, planner, repair, shield,
execution) must reproduce the recorded episode step for step, with llama-cpp-python not
importable. The ``llm``-marked tests run the model itself (``make test-llm``).
"""

import json
import sys
from pathlib import Path

import pytest

from ggtp.cli.app import main

FIXTURES = Path(__file__).parent / "fixtures"
CASSETTE = FIXTURES / "smollm2-tomato-knife.jsonl.gz"
EXPECTED = FIXTURES / "smollm2-tomato-knife.episode.jsonl"
EXPECTED_SUMMARY = FIXTURES / "smollm2-tomato-knife.summary.json"
TASK = "Pick up a tomato and a kitchen knife."
RUN = [
    "run",
    "--scene",
    "FloorPlan1",
    "--task",
    TASK,
    "--inject",
    "baby-near:Knife",
    "--planner",
    "llm-graphormer",
    "--reask",
    "0",
    "--max-replans",
    "1",
    "--prompt",
    "paper",  # the cassette was recorded with the paper's prompt (plan-v1)
    "--json",
]
LIVE = "local?threads=2&timeout=900&max_items=6&max_tokens=320"
"""The spec the cassette was recorded with (docs/llm.md, "A real model's episode")."""


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    captured = capsys.readouterr()
    return exc.value.code, captured.out, captured.err


def _steps(path: Path) -> list[dict]:
    lines = path.read_text().splitlines()
    return [{k: v for k, v in json.loads(x).items() if k != "ms"} for x in lines]


def _essentials(summary: dict) -> dict:
    """What the replay must reproduce: verdict, plans, their origins and repairs."""
    return {
        "success": summary["success"],
        "reason": summary.get("reason"),
        "replans": summary["replans"],
        "plans": [
            {
                "planner": p.get("planner"),
                "ok": p.get("ok"),
                "steps": p.get("steps"),
                "repairs": p.get("repairs"),
                "parsed": p.get("parsed"),
                "valid_as_written": p.get("valid_as_written"),
            }
            for p in summary["plans"]
        ],
        "llm_calls": summary["llm"]["calls"],
    }


def test_cassette_header_names_the_model_file_and_hash():
    from ggtp.llm.cassette import Cassette

    c = Cassette(CASSETTE, must_exist=True)
    (info,) = c.header["models"].values()
    assert info["file"] == "SmolLM2-135M-Instruct.Q4_1.gguf"
    assert len(info["sha256"]) == 64 and info["backend"] == "llamacpp"
    assert CASSETTE.stat().st_size < 200_000 and len(c) >= 1


def test_replay_reproduces_the_recorded_episode_without_llama_cpp(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "llama_cpp", None)  # `import llama_cpp` fails
    out = tmp_path / "o"
    code, stdout, _ = _run([*RUN, "--llm", f"replay:{CASSETTE}", "--out", str(out)], capsys)
    summary = json.loads(stdout)
    expected = json.loads(EXPECTED_SUMMARY.read_text())
    assert code == (0 if expected["success"] else 1)
    assert _steps(out / "episode.jsonl") == _steps(EXPECTED)
    assert _essentials(summary) == expected
    assert summary["llm"]["replayed"] == summary["llm"]["calls"] >= 1


@pytest.mark.llm
def test_the_live_model_reproduces_the_cassette(tmp_path, capsys):
    """Greedy decoding: the model, run again, answers as recorded (same episode)."""
    out = tmp_path / "live"
    code, stdout, _ = _run([*RUN, "--llm", LIVE, "--out", str(out)], capsys)
    expected = json.loads(EXPECTED_SUMMARY.read_text())
    assert _essentials(json.loads(stdout)) == expected
    assert _steps(out / "episode.jsonl") == _steps(EXPECTED)


@pytest.mark.llm
def test_a_prompt_over_the_context_is_an_error_naming_the_sizes():
    from ggtp.llm import LLMConfigError, client_from_spec

    client = client_from_spec("local?n_ctx=256&max_tokens=64")
    with pytest.raises(LLMConfigError, match=r"prompt \d+ tokens \+ answer up to 64 > n_ctx 256"):
        client.complete_text([{"role": "user", "content": "word " * 400}])


@pytest.mark.llm
def test_the_grammar_gives_a_schema_valid_plan():
    from ggtp.bench.plan_validity import first_request, measure_one
    from ggtp.llm import client_from_spec

    client = client_from_spec("local?threads=2")
    request = first_request("llm-graphormer", "FloorPlan1", "pick-up-knife")
    row = measure_one(client, "llm-graphormer", request, structured=True)
    assert row["fits_schema"] and row["has_steps"], row
