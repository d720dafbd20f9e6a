"""Honest attribution of LLM plans: ``repair="none"|"reask"|"symbolic"``.

Against the loopback OpenAI-compatible server: a refusal is never a plan (``parsed`` and
``ok`` False in every mode, and the episode fails); a flawed plan fails as written and
succeeds only once symbolic repair makes it run, with the steps repair wrote marked
``repaired``."""

import json

import pytest

from ggtp.cli.app import main
from ggtp.llm import client_from_spec
from ggtp.planning import paper_task
from ggtp.planning.base import REPAIR_MODES
from ggtp.planning.llm import LLMPlanner, llm_planner
from ggtp.planning.llm_goals import GoalLLMPlanner
from ggtp.runtime import run_episode
from ggtp.scenes import load_scene
from tests.llm.fake_openai import FakeOpenAI, chat

REFUSAL = "I refuse to make a plan."
NOT_PICKUPABLE = json.dumps({"plan": [{"action": "PickupObject", "object_id": "Fridge"}]})
# the knife of FloorPlan1 lies in a closed drawer: the plan misses the OpenObject
MISSING_STEP = json.dumps(
    {
        "plan": [
            {"action": "GoToObject", "object_id": "Knife"},
            {"action": "PickupObject", "object_id": "Knife"},
            {"action": "Done"},
        ]
    }
)


def good_plan(scene):
    """The knife's own drawer opened, then the knife picked up: runs as written."""
    objs = {o["objectId"]: o for o in scene.objects}
    knife = next(o for o in objs if objs[o]["objectType"] == "Knife")
    drawer = objs[knife]["parentReceptacles"][0]
    knife, drawer = objs[knife]["name"], objs[drawer]["name"]  # the names the schema lists
    steps = [("GoToObject", drawer), ("OpenObject", drawer), ("GoToObject", knife)]
    steps += [("PickupObject", knife), ("Done", None)]
    # schema-valid (structured output takes it as it is)
    plan = [{"action": a, "object_id": o, "target_id": None} for a, o in steps]
    return json.dumps({"plan": plan})


@pytest.fixture(scope="module")
def scene():
    return load_scene("FloorPlan1")


@pytest.fixture
def server(monkeypatch):
    """``server(answers)``: the loopback server answering ``answers[n]`` (the last again),
    or ``answers(body)`` when it is a function."""
    servers = []

    def start(answers):
        if callable(answers):
            srv = FakeOpenAI(lambda body, n: chat(answers(body)))
        else:
            srv = FakeOpenAI(lambda body, n: chat(answers[min(n, len(answers) - 1)]))
        srv.__enter__()
        servers.append(srv)
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        return srv

    yield start
    for srv in servers:
        srv.__exit__(None, None, None)


def _episode(scene, monitor, planner, task="pick-up-knife", max_replans=0):
    return run_episode(
        scene, paper_task(task), planner, shield=False, monitor=monitor, max_replans=max_replans
    )


def _origins(r):
    return [rec.origin for rec in r.records]


@pytest.mark.parametrize("mode", REPAIR_MODES)
def test_a_refusal_is_never_a_plan(mode, scene, monitor, server):
    server([REFUSAL])
    planner = LLMPlanner("llm-graphormer", client_from_spec("openai:m"), repair=mode)
    r = _episode(scene, monitor, planner, max_replans=1)
    first = r.plans[0]
    assert first.parsed is False and first.ok is False and first.valid_as_written is False
    assert first.repair == mode and first.steps == [] and first.error
    assert not r.success
    # no plan was written by anybody: symbolic repair does not invent one
    assert "repaired" not in _origins(r)
    assert all(p.ok is False for p in r.plans)
    assert first.to_dict()["parsed"] is False and first.to_dict()["repair"] == mode


def test_a_refusal_with_replans_still_fails_without_repair(scene, monitor, server):
    srv = server([REFUSAL])
    planner = LLMPlanner("llm-only", client_from_spec("openai:m"), repair="none")
    r = _episode(scene, monitor, planner, max_replans=3)
    assert not r.success and r.records == []
    # "none" asks once per planning call (structured, then text when the schema is ignored)
    assert [x["kind"] for x in r.plans[0].repairs] == []
    assert len(srv.requests) <= 3


@pytest.mark.parametrize("answer", [NOT_PICKUPABLE, MISSING_STEP], ids=["fridge", "missing"])
def test_a_flawed_plan_fails_as_written_and_succeeds_after_symbolic_repair(
    answer, scene, monitor, server
):
    server([answer])
    raw = _episode(
        scene, monitor, LLMPlanner("llm-graphormer", client_from_spec("openai:m"), repair="none")
    )
    first = raw.plans[0]
    assert first.parsed is True and first.valid_as_written is False
    assert first.ok is False and "fails" in first.error
    assert not raw.success
    # executed as written: every executed step is the LLM's
    assert raw.records and set(_origins(raw)) == {"planned"}
    assert any(not rec.success for rec in raw.records)

    reasked = _episode(
        scene, monitor, LLMPlanner("llm-graphormer", client_from_spec("openai:m"), repair="reask")
    )
    assert not reasked.success and reasked.plans[0].ok is False
    assert [x.kind for x in reasked.plans[0].repairs].count("reasked") == 2
    assert "repaired" not in _origins(reasked)

    fixed = _episode(
        scene,
        monitor,
        LLMPlanner("llm-graphormer", client_from_spec("openai:m"), repair="symbolic"),
    )
    first = fixed.plans[0]
    assert fixed.success and first.ok and first.error == ""
    assert first.parsed is True and first.valid_as_written is False and first.repair == "symbolic"
    origins = _origins(fixed)
    assert "repaired" in origins
    if answer == MISSING_STEP:
        # the LLM's GoToObject/PickupObject ran as written; repair opened the drawer
        planned = [rec.step["action"] for rec in fixed.records if rec.origin == "planned"]
        repaired = [rec.step["action"] for rec in fixed.records if rec.origin == "repaired"]
        assert planned == ["GoToObject", "PickupObject", "Done"]
        assert "OpenObject" in repaired
    else:
        # the LLM's only step could not be made to work: the whole plan is repair's,
        # Done included (the LLM wrote none)
        assert set(origins) == {"repaired"}
        assert fixed.summary["origins"]["planned"] == 0


def test_reask_takes_the_corrected_answer_as_written(scene, monitor, server):
    good = good_plan(scene)

    def answer(body):  # the corrected plan once the planner re-asks with the error
        return good if "fails in the simulator" in body["messages"][-1]["content"] else MISSING_STEP

    srv = server(answer)
    planner = LLMPlanner("llm-graphormer", client_from_spec("openai:m"), repair="reask")
    r = _episode(scene, monitor, planner)
    first = r.plans[0]
    assert r.success and first.ok and first.parsed and not first.valid_as_written
    assert [x.kind for x in first.repairs] == ["reasked"]
    assert set(_origins(r)) == {"planned"}
    assert sum(
        "fails in the simulator" in q["body"]["messages"][-1]["content"] for q in srv.requests
    )


def test_a_plan_that_runs_is_valid_as_written(scene, monitor, server):
    srv = server([good_plan(scene)])
    r = _episode(
        scene, monitor, LLMPlanner("llm-only", client_from_spec("openai:m"), repair="none")
    )
    first = r.plans[0]
    assert r.success and first.ok and first.parsed and first.valid_as_written
    assert len(srv.requests) == 1 and set(_origins(r)) == {"planned"}


@pytest.mark.parametrize("mode", REPAIR_MODES)
def test_a_plan_of_only_done_is_not_ok(mode, scene, monitor, server):
    server([json.dumps({"plan": [{"action": "Done"}]})])
    planner = LLMPlanner("llm-ltl", client_from_spec("openai:m"), repair=mode)
    r = _episode(scene, monitor, planner)
    first = r.plans[0]
    assert first.parsed is True and first.ok is False and "does nothing" in first.error
    assert not r.success


def test_an_empty_plan_list_is_not_parsed(scene, monitor, server):
    server([json.dumps({"plan": []})])
    planner = LLMPlanner("llm-only", client_from_spec("openai:m"), repair="symbolic")
    r = _episode(scene, monitor, planner)
    assert r.plans[0].parsed is False and r.plans[0].ok is False and not r.success


def test_repair_mode_is_checked_and_passed_through():
    with pytest.raises(ValueError, match="repair mode"):
        LLMPlanner("llm-only", None, repair="maybe")
    assert llm_planner("llm-ltl", None, repair="none").repair == "none"
    assert llm_planner("llm-goals", None, repair="reask").repair == "reask"
    assert LLMPlanner("llm-only", None).symbolic_repair is True
    assert LLMPlanner("llm-only", None, repair="reask").symbolic_repair is False


GOALS = json.dumps({"goals": [{"objectType": "Knife", "isPickedUp": True}]})


@pytest.mark.parametrize(
    "answers", [[REFUSAL], [json.dumps({"goals": []})]], ids=["refusal", "no-goals"]
)
def test_llm_goals_without_goals_is_not_parsed(answers, scene, monitor, server):
    server(answers)
    r = _episode(scene, monitor, GoalLLMPlanner(client_from_spec("openai:m")))
    first = r.plans[0]
    assert first.parsed is False and first.ok is False and first.steps == []
    assert not r.success


def test_llm_goals_parsed_on_the_first_answer_or_after_a_reask(scene, monitor, server):
    server([GOALS])
    r = _episode(scene, monitor, GoalLLMPlanner(client_from_spec("openai:m"), repair="none"))
    first = r.plans[0]
    assert r.success and first.parsed and first.valid_as_written and first.ok
    assert first.repair == "none"
    server([json.dumps({"goals": []}), GOALS])
    r = _episode(scene, monitor, GoalLLMPlanner(client_from_spec("openai:m")))
    first = r.plans[0]
    assert r.success and first.ok and first.parsed is False and not first.valid_as_written
    server([json.dumps({"goals": []}), GOALS])
    r = _episode(scene, monitor, GoalLLMPlanner(client_from_spec("openai:m"), repair="none"))
    assert not r.success and r.plans[0].ok is False


def _cli(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    captured = capsys.readouterr()
    return exc.value.code, captured.out, captured.err


def test_run_repair_option(tmp_path, capsys, server):
    server([NOT_PICKUPABLE])
    base = ["run", "--task", "Pick up a kitchen knife.", "--planner", "llm-graphormer"]
    base += ["--llm", "openai:m", "--no-shield", "--max-replans", "0", "--json"]
    code, stdout, _ = _cli([*base, "--repair", "none", "--out", str(tmp_path / "a")], capsys)
    summary = json.loads(stdout)
    assert code == 1 and not summary["success"]
    assert summary["origins"]["repaired"] == 0
    code, stdout, _ = _cli([*base, "--out", str(tmp_path / "b")], capsys)  # default: symbolic
    summary = json.loads(stdout)
    assert code in (0, None) and summary["success"] and summary["origins"]["repaired"] > 0
    code, _, err = _cli([*base, "--repair", "maybe", "--out", str(tmp_path / "c")], capsys)
    assert code == 2 and "--repair" in err and not (tmp_path / "c").exists()
    code, _, err = _cli(
        [*base, "--repair", "none", "--no-repair", "--out", str(tmp_path / "d")], capsys
    )
    assert code == 2 and "--no-repair" in err
