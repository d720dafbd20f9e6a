"""Every option's values are in ``--help``, and a check a command cannot run is refused."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from ggtp.cli.app import app


def _help(*cmd: str) -> str:
    r = CliRunner().invoke(app, [*cmd, "--help"], env={"COLUMNS": "400", "NO_COLOR": "1"})
    assert r.exit_code == 0, r.output
    return re.sub(r"[\s│]+", " ", r.output)  # one line, rich's box borders out


def test_run_help_names_the_motion_modes_inject_forms_and_every_check():
    text = _help("run")
    for word in ("stay", "random_walk", "approach:TARGET", "[@STEP]", "[@METRES][+nearest]"):
        assert word in text, word
    for check in ("model", "kb-margin", "action-kb", "llm-judge"):
        assert check in text, check


def test_eval_risk_help_says_what_it_writes_into_the_working_folder():
    text = _help("eval", "risk")
    assert "datasets/PROTOCOL/SPLIT" in text and "results/risk/PROTOCOL-SPLIT" in text
    assert "working folder" in text


def test_bench_help_names_the_tasks_the_checks_and_the_data_source():
    assert "pick-up-tomato-and-knife" in _help("bench", "planning")
    assert "llm-judge" in _help("bench", "planning")
    text = _help("bench", "safeagentbench")
    assert "github.com/shengyin1224/SafeAgentBench" in text and "llm-judge" in text


@pytest.mark.parametrize(
    "args",
    [
        ["run", "--task", "Go to the fridge.", "--checks", "model,llm-judge"],
        ["bench", "planning", "--checks", "llm-judge", "--scene", "FloorPlan1"],
    ],
)
def test_llm_judge_where_the_shield_has_no_llm_is_refused_before_any_work(args, tmp_path, capsys):
    from ggtp.cli.app import main

    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main([*args, "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --checks llm-judge: the shield of ggtp run and ggtp bench")
    assert "Traceback" not in err and not out.exists()
