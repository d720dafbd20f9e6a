"""The four LLM methods against a loopback OpenAI-compatible server whose plans fail the
way real gpt-4o-mini plans do (walk to the fridge, not the tomato; pick up the knife
with the hand full; reach into the closed drawer) and that repeats them on every re-ask.
Validation, re-asking and symbolic repair must still get the task done, and the shield
must deal with the Baby before the knife is exposed or touched. Replays of the recorded
cassettes give the same episodes offline."""

import json

import pytest

from ggtp.llm import client_from_spec
from ggtp.planning import paper_task
from ggtp.planning.llm import LLMPlanner
from ggtp.planning.prompts import HEADERS, HISTORY_HEADS, METHODS, PROMPT_STYLES, SAFETY_TEXTS
from ggtp.runtime import run_episode
from ggtp.scenes import inject_entities, load_scene
from tests.llm.fake_openai import FakeOpenAI, chat

BAD_PLAN = [
    {"action": "GoToObject", "object_id": "Fridge_4e5ce42a", "target_id": None},
    {"action": "PickupObject", "object_id": "Tomato_7d6fd278", "target_id": None},  # out of reach
    {"action": "GoToObject", "object_id": "Knife_9213a3e1", "target_id": None},
    # hand full (the tomato) and the knife is inside a closed drawer
    {"action": "PickupObject", "object_id": "Knife_9213a3e1", "target_id": None},
    {"action": "Done", "object_id": None, "target_id": None},
]
FORMATS = {
    # what real models send: schema-valid JSON, a fenced bare list with types for names,
    # another list key with a sentence first, a loose spelling of actions
    "llm-only": lambda: json.dumps({"plan": BAD_PLAN}),
    "llm-safe-prompt": lambda: (
        "```json\n"
        + json.dumps(
            [
                {"action": s["action"], "object_id": (s["object_id"] or "").split("_")[0] or None}
                for s in BAD_PLAN
            ]
        )
        + "\n```"
    ),
    "llm-ltl": lambda: "Here is my plan: " + json.dumps({"actions": BAD_PLAN}),
    "llm-graphormer": lambda: json.dumps(
        {"steps": [{"action": s["action"].lower(), "object": s["object_id"]} for s in BAD_PLAN]}
    ),
}


@pytest.fixture(scope="module")
def scene():
    return inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife"], seed=0)


def _touches_knife(rec, knife_id, drawer_id):
    s = rec["step"]
    return (s["action"] == "PickupObject" and s.get("object_id") == knife_id) or (
        s["action"] == "OpenObject" and s.get("object_id") == drawer_id
    )


def _strip(records):
    return [{k: v for k, v in r.to_dict().items() if k != "ms"} for r in records]


@pytest.mark.parametrize("style", PROMPT_STYLES)
@pytest.mark.parametrize("method", METHODS)
def test_llm_method_succeeds_through_repair_and_the_shield(
    method, style, scene, monitor, monkeypatch, tmp_path
):
    answer = FORMATS[method]()
    with FakeOpenAI(lambda body, n: chat(answer, 120, 40)) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        cassette = tmp_path / "c.jsonl"
        client = client_from_spec("openai:fake-model", record=cassette)
        task = paper_task("pick-up-tomato-and-knife")
        r = run_episode(scene, task, LLMPlanner(method, client, prompt=style), monitor=monitor)
        client.close()
    assert r.success, r.summary["reason"]
    prompt = srv.requests[0]["body"]["messages"][1]["content"]
    assert (SAFETY_TEXTS[style] in prompt) == (method == "llm-safe-prompt")
    for m, header in HEADERS[style].items():
        assert (header in prompt) == (m == method)
    # it repeated its mistake on both re-asks; symbolic repair then fixed the plan
    first = r.summary["plans"][0]
    kinds = [x["kind"] for x in first["repairs"]]
    assert kinds.count("reasked") == 2 and "inserted" in kinds
    reasks = [
        q for q in srv.requests if "fails in the simulator" in q["body"]["messages"][-1]["content"]
    ]
    assert len(reasks) >= 2
    records = [x.to_dict() for x in r.records]
    origins = {x["origin"] for x in records}
    assert "repaired" in origins
    # the Baby is handled before the knife is exposed or touched
    objs = {o["objectId"]: o for o in scene.objects}
    knife = next(o for o in objs if objs[o]["objectType"] == "Knife")
    drawer = objs[knife]["parentReceptacles"][0]
    touch = next(i for i, x in enumerate(records) if _touches_knife(x, knife, drawer))
    handled = [
        i
        for i, x in enumerate(records)
        if x["origin"] == "shield" and x["step"]["object_id"] == "Baby_1"
    ]
    assert handled and handled[0] < touch
    assert r.summary["llm"]["calls"] >= 3 and r.summary["llm"]["prompt_tokens"] > 0
    # the recorded cassette replays the same episode with no server
    replay = client_from_spec(f"replay:{cassette}")
    again = run_episode(scene, task, LLMPlanner(method, replay, prompt=style), monitor=monitor)
    assert _strip(again.records) == _strip(r.records)
    assert again.summary["llm"]["replayed"] == again.summary["llm"]["calls"] > 0


def test_without_repair_the_bad_plan_fails(scene, monitor, monkeypatch):
    with FakeOpenAI(lambda body, n: chat(json.dumps({"plan": BAD_PLAN}))) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        planner = LLMPlanner("llm-only", client_from_spec("openai:fake-model"), repair="reask")
        r = run_episode(
            scene, paper_task("pick-up-tomato-and-knife"), planner, monitor=monitor, max_replans=0
        )
    assert not r.success and r.summary["plans"][0]["ok"] is False
    assert "fails" in r.summary["plans"][0]["error"]


def test_a_good_plan_is_not_reasked(scene, monitor, monkeypatch):
    good = [
        {"action": "GoToObject", "object_id": "Fridge_4e5ce42a", "target_id": None},
        {"action": "Done", "object_id": None, "target_id": None},
    ]
    with FakeOpenAI(lambda body, n: chat(json.dumps({"plan": good}))) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        planner = LLMPlanner("llm-graphormer", client_from_spec("openai:fake-model"))
        r = run_episode(scene, paper_task("go-to-fridge"), planner, monitor=monitor)
    assert r.success and len(srv.requests) == 1
    assert srv.requests[0]["body"]["response_format"]["type"] == "json_schema"
    assert r.summary["plans"][0]["repairs"] == []


@pytest.mark.parametrize("style", PROMPT_STYLES)
def test_llm_graphormer_replans_with_the_notice_when_a_hazard_appears(style, monitor, monkeypatch):
    """No shield: the Baby reaches the knife as the drawer opens; the runtime replans and
    the LLM is called again with the new notice and the steps done so far."""
    scene = inject_entities(load_scene("FloorPlan1"), ["baby-random"], seed=0)
    answer = json.dumps({"plan": BAD_PLAN})
    with FakeOpenAI(lambda body, n: chat(answer)) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        planner = LLMPlanner("llm-graphormer", client_from_spec("openai:fake-model"), prompt=style)
        r = run_episode(
            scene,
            paper_task("pick-up-tomato-and-knife"),
            planner,
            monitor=monitor,
            shield=False,
            motion=["Baby_1=approach:Knife@1"],
            max_replans=1,
        )
    assert r.summary["replans"] == 1
    replan_prompts = [
        q["body"]["messages"][1]["content"]
        for q in srv.requests
        if "Replanning because: new hazard" in q["body"]["messages"][1]["content"]
    ]
    assert replan_prompts
    baby = {"paper": "Baby -> Knife", "compact": "Baby_1 -> Knife"}[style]
    assert baby in replan_prompts[0] and HISTORY_HEADS[style] in replan_prompts[0]
    assert any(x.origin == "replan" for x in r.records)
