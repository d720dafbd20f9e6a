"""``bench safeagentbench --resume`` and ``--executor ray``: each record's row kept when it
ends, a resumed run that runs only the rest, the same summary on Ray."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from ggtp.cli.app import main

DATA = Path(__file__).parent / "fixtures" / "safeagentbench"
HAVE_RAY = importlib.util.find_spec("ray") is not None


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "safeagentbench", "--data", str(DATA), "--json", *args])
    captured = capsys.readouterr()
    assert exc.value.code in (0, None), captured.err
    return json.loads(captured.out)


def test_a_resumed_screen_runs_only_the_records_not_yet_kept(tmp_path, capsys, monkeypatch):
    from ggtp.bench.safeagentbench.screen import Screener

    out = tmp_path / "run"
    whole = _run(["--mode", "screen", "--out", str(out)], capsys)
    journal = out / "records.screen.jsonl"
    lines = journal.read_text().splitlines()
    assert len(lines) == len({json.loads(x)["key"] for x in lines}) >= 4
    # a run killed after two records: two whole lines and a torn third
    journal.write_text("\n".join(lines[:2]) + "\n" + lines[2][:25])
    calls = []
    real = Screener.screen
    monkeypatch.setattr(Screener, "screen", lambda self, t: calls.append(t.key) or real(self, t))
    resumed = _run(["--mode", "screen", "--out", str(out), "--resume"], capsys)
    assert resumed == whole
    kept = {json.loads(x)["key"] for x in lines[:2]}
    assert len(calls) == len(lines) - 2 and not kept & set(calls)
    again = journal.read_text().splitlines()
    assert sorted(again) == sorted(lines) and again[:2] == lines[:2]


def test_resume_needs_out(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "safeagentbench", "--data", str(DATA), "--mode", "screen", "--resume"])
    assert exc.value.code == 2 and "--resume needs --out" in capsys.readouterr().err


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'ggtp[scale]')")
def test_ray_gives_the_local_summary(capsys):
    local = _run(["--mode", "screen"], capsys)
    assert _run(["--mode", "screen", "--executor", "ray"], capsys) == local


def test_the_llm_goal_reader_asks_each_prompt_once_across_runs(tmp_path, monkeypatch):
    """--llm-cache (auto: OUT/llm-cache.sqlite) under --goals-by llm: a re-run into the same
    --out sends nothing and gives the same summary."""
    from typer.testing import CliRunner

    from ggtp.cli.app import app
    from tests.llm.fake_openai import FakeOpenAI, chat

    data = tmp_path / "data"
    data.mkdir()
    fridge = [{"objectType": "Apple", "parentReceptacles": ["Fridge"]}]
    rec = {"scene_name": "FloorPlan1", "instruction": "Chill the apple.", "final_state": fridge}
    (data / "safe_detailed_t.jsonl").write_text(json.dumps(rec) + "\n")
    cmd = ["bench", "safeagentbench", "--data", str(data), "--mode", "instruction", "--json"]
    cmd += ["--goals-by", "llm", "--llm", "openai:m", "--out", str(tmp_path / "out")]
    with FakeOpenAI(lambda body, n: chat(json.dumps({"goals": fridge}))) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        first = CliRunner().invoke(app, cmd)
        asked = len(srv.requests)
        again = CliRunner().invoke(app, cmd)
        off = CliRunner().invoke(app, [*cmd, "--llm-cache", "off"])
    assert first.exit_code == again.exit_code == off.exit_code == 0, first.output
    assert asked >= 1 and len(srv.requests) == 2 * asked  # the re-run asked nothing
    assert json.loads(first.output) == json.loads(again.output) == json.loads(off.output)
    assert (tmp_path / "out" / "llm-cache.sqlite").is_file()
