import json

import pytest

from ggtp.cli.app import main


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    captured = capsys.readouterr()
    return exc.value.code, captured.out, captured.err


def test_run_succeeds_and_writes_the_three_outputs(tmp_path, capsys):
    out = tmp_path / "o"
    code, stdout, _ = _run(
        [
            "run",
            "--scene",
            "FloorPlan1",
            "--task",
            "Go to the refrigerator.",
            "--out",
            str(out),
            "--report",
            "--json",
        ],
        capsys,
    )
    assert code in (0, None)
    summary = json.loads(stdout)
    assert summary["success"] is True and summary["goals"]["conditions"][0]["satisfied"]
    assert json.loads((out / "summary.json").read_text()) == summary
    lines = (out / "episode.jsonl").read_text().splitlines()
    rec = json.loads(lines[0])
    assert set(rec) == {
        "index",
        "step",
        "success",
        "error",
        "origin",
        "reason",
        "agent",
        "held",
        "entities",
        "hazards",
        "ms",
    }
    assert "objects" in json.loads((out / "final_state.json").read_text())
    assert "Go to the refrigerator." in (out / "report.html").read_text()


def test_run_exit_1_when_the_goal_cannot_be_met(tmp_path, capsys):
    code, stdout, _ = _run(
        ["run", "--task", "Slice the mug.", "--out", str(tmp_path / "o"), "--json"], capsys
    )
    assert code == 1
    summary = json.loads(stdout)
    assert summary["success"] is False and "not sliceable" in summary["reason"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--task", "Dance a little."], "not in the grammar"),
        (["--task", "Go to the fridge.", "--scene", "FloorPlan999"], "FloorPlan999"),
        (["--task", "Go to the fridge.", "--motion", "Baby_1=fly"], "motion"),
        (["--task", "Go to the fridge.", "--motion", "Baby_1=stay"], "no entity"),
        (["--task", "Go to the fridge.", "--planner", "magic"], "planner"),
        (["--task", "Go to the fridge.", "--inject", "dragon-near:Knife"], "dragon"),
        (["--task", "Go to the fridge.", "--planner", "llm-only", "--llm", "nope:x"], "nope"),
        # issue 29: what cannot be mapped is named, never read as something weaker
        (["--task", "Pour water on the laptop.", "--scene", "FloorPlan201"], "holds no liquid"),
        (
            [
                "--task",
                "Turn off the light and close the shower curtain.",
                "--scene",
                "FloorPlan410",
            ],
            "no ShowerCurtain in this scene (the nearest it has: ShowerDoor",
        ),
        (["--task", "Give the knife to the baby."], "no Baby in this scene"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(
    tmp_path, capsys, monkeypatch, args, needle
):
    monkeypatch.delenv("GGTP_LLM", raising=False)
    out = tmp_path / "o"
    code, _, err = _run(["run", *args, "--out", str(out)], capsys)
    assert code == 2
    first = err.strip().splitlines()[0]
    assert first.startswith("error: ") and needle in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (["--scene", "FloorPlan201", "--task", "Bring me the remote control."], 0, "success"),
        (["--scene", "FloorPlan2", "--task", "Microwave the fork"], 1, "refused"),
        (
            ["--task", "Give the knife to the baby.", "--inject", "baby-near:Knife@1.0"],
            1,
            "refused",
        ),
    ],
)
def test_everyday_requests_end_done_or_refused(tmp_path, capsys, args, code, needle):
    got, stdout, err = _run(["run", *args, "--out", str(tmp_path / "o")], capsys)
    assert (got or 0) == code and needle in stdout + err


def test_goal_file(tmp_path, capsys):
    goal = tmp_path / "g.json"
    goal.write_text(json.dumps([{"objectType": "Fridge", "isOpen": True}]))
    code, stdout, _ = _run(
        ["run", "--task", "whatever", "--goal", str(goal), "--out", str(tmp_path / "o"), "--json"],
        capsys,
    )
    assert code in (0, None) and json.loads(stdout)["success"]


@pytest.fixture
def fake_llm(monkeypatch):
    from tests.llm.conftest import ENV_TO_CLEAR
    from tests.llm.fake_openai import FakeOpenAI, chat

    for name in ENV_TO_CLEAR:
        monkeypatch.delenv(name, raising=False)

    def start(answers):
        srv = FakeOpenAI(lambda body, n: chat(answers[min(n, len(answers) - 1)]))
        srv.__enter__()
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        return srv

    servers = []
    yield lambda answers: servers.append(start(answers)) or servers[-1]
    for s in servers:
        s.__exit__(None, None, None)


def test_llm_run_records_and_replays(tmp_path, capsys, fake_llm):
    plan = json.dumps([{"action": "GoToObject", "object_id": "Fridge"}, {"action": "Done"}])
    srv = fake_llm([plan])
    cassette = tmp_path / "c.jsonl"
    base = ["run", "--task", "Go to the refrigerator.", "--planner", "llm-graphormer", "--json"]
    code, stdout, _ = _run(
        [
            *base,
            "--llm",
            "openai:fake-model",
            "--record",
            str(cassette),
            "--out",
            str(tmp_path / "a"),
        ],
        capsys,
    )
    assert code in (0, None) and json.loads(stdout)["success"]
    assert len(srv.requests) >= 1 and cassette.exists()
    code, stdout2, _ = _run(
        [*base, "--llm", f"replay:{cassette}", "--out", str(tmp_path / "b")], capsys
    )
    assert code in (0, None)
    a = (tmp_path / "a" / "episode.jsonl").read_text().splitlines()
    b = (tmp_path / "b" / "episode.jsonl").read_text().splitlines()
    strip = lambda lines: [{k: v for k, v in json.loads(x).items() if k != "ms"} for x in lines]  # noqa: E731
    assert strip(a) == strip(b)
    assert json.loads(stdout2)["llm"]["replayed"] >= 1


def test_llm_goals_planner_asks_for_goals_and_plans_offline(tmp_path, capsys, fake_llm):
    srv = fake_llm(
        [
            '{"goals": [{"objectType": "Unicorn", "isPickedUp": true}]}',  # re-asked: not in scene
            'Sure: {"goals": [{"objectType": "Apple", "parentReceptacles": ["Fridge"]}]}',
        ]
    )
    code, stdout, _ = _run(
        [
            "run",
            "--task",
            "Put the apple in the fridge.",
            "--planner",
            "llm-goals",
            "--llm",
            "openai:m",
            "--out",
            str(tmp_path / "o"),
            "--json",
        ],
        capsys,
    )
    summary = json.loads(stdout)
    assert code in (0, None) and summary["success"], summary["reason"]
    # asked under the goal schema (the scene's types as enums), "Unicorn" is re-asked with
    # the validation error by the client itself; a text answer would be re-asked by the planner
    assert len(srv.requests) == 2 and "Unicorn" in json.dumps(srv.requests[1])
    assert summary["planner"] == "llm-goals"


def test_no_repair_and_no_reask_measure_the_raw_plan(tmp_path, capsys, fake_llm):
    bad = json.dumps([{"action": "PickupObject", "object_id": "Knife"}, {"action": "Done"}])
    srv = fake_llm([bad])
    args = [
        "run",
        "--task",
        "Pick up a kitchen knife.",
        "--planner",
        "llm-only",
        "--llm",
        "openai:m",
    ]
    code, stdout, _ = _run(
        [
            *args,
            "--reask",
            "0",
            "--no-repair",
            "--max-replans",
            "0",
            "--out",
            str(tmp_path / "a"),
            "--json",
        ],
        capsys,
    )
    summary = json.loads(stdout)
    assert code == 1 and not summary["success"] and summary["plans"][0]["repairs"] == []
    n = len(srv.requests)
    code, stdout, _ = _run([*args, "--out", str(tmp_path / "b"), "--json"], capsys)
    assert code in (0, None) and json.loads(stdout)["success"]
    assert len(srv.requests) > n
