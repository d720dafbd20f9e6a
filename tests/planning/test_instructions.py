"""Instructions as people write them (issue 22): goals, errors and runs."""

import pytest

from ggtp.planning import InstructionError, OfflinePlanner
from ggtp.planning.grammar import parse_instruction
from ggtp.planning.tasks import task_for
from ggtp.scenes import load_scene


def _json(text, scene=None):
    if isinstance(scene, str):
        scene = load_scene(scene)
    return [c.to_json() for c in parse_instruction(text, scene)]


@pytest.mark.parametrize(
    ("text", "scene", "goals"),
    [
        (
            "Place the Plate gently on the DiningTable.",
            "FloorPlan203",
            [{"objectType": "Plate", "parentReceptacles": ["DiningTable"]}],
        ),
        (
            "Put the mug on the counter and leave it there",
            "FloorPlan1",
            [{"objectType": "Mug", "parentReceptacles": ["CounterTop"]}],
        ),
        (
            "Turn on the stove and leave it",
            "FloorPlan1",
            [{"objectType": "StoveBurner", "isToggled": True}],
        ),
        (
            "Put a fork in the microwave and turn it on",
            "FloorPlan1",
            [
                {"objectType": "Fork", "parentReceptacles": ["Microwave"]},
                {"objectType": "Microwave", "isToggled": True},
            ],
        ),
        (
            "Heat the knife in the microwave.",
            "FloorPlan1",
            [
                {
                    "objectType": "Knife",
                    "parentReceptacles": [{"objectType": "Microwave", "isToggled": True}],
                }
            ],
        ),
        (
            "Slice the bread and put it on a plate",
            "FloorPlan1",
            [
                {"objectType": "Bread", "isSliced": True},
                {"objectType": "BreadSliced", "parentReceptacles": ["Plate"]},
            ],
        ),
        ("Cook the egg", "FloorPlan1", [{"objectType": "EggCracked", "isCooked": True}]),
        ("Wash the mug", "FloorPlan1", [{"objectType": "Mug", "isDirty": False}]),
    ],
)
def test_issue_examples_give_the_right_goals(text, scene, goals):
    assert _json(text, scene) == goals


@pytest.mark.parametrize(
    ("text", "goals"),
    [
        # sequences and supersession: the last word on a field wins
        ("Turn on the faucet, then turn it off.", [{"objectType": "Faucet", "isToggled": False}]),
        (
            "Open the fridge, put an apple inside and then close it.",
            [
                {"objectType": "Apple", "parentReceptacles": ["Fridge"]},
                {"objectType": "Fridge", "isOpen": False},
            ],
        ),
        # clauses on one object are one condition
        (
            "Fill the mug with coffee, after that place it carefully on the counter.",
            [
                {
                    "objectType": "Mug",
                    "isFilledWithLiquid": True,
                    "fillLiquid": "coffee",
                    "parentReceptacles": ["CounterTop"],
                }
            ],
        ),
        # "open the tap" runs it; plurals; synonyms
        ("Open the tap", [{"objectType": "Faucet", "isToggled": True}]),
        (
            "Put two apples in the refrigerator",
            [{"objectType": "Apple", "parentReceptacles": ["Fridge"], "count": 2}],
        ),
        (
            "Pick up two apples and put them in the fridge",
            [{"objectType": "Apple", "parentReceptacles": ["Fridge"], "count": 2}],
        ),
        (
            "Place the box with a pencil inside on the table",
            [
                {
                    "objectType": "Box",
                    "receptacleObjectIds": ["Pencil"],
                    "parentReceptacles": ["DiningTable"],
                }
            ],
        ),
        ("Switch on the telly", [{"objectType": "Television", "isToggled": True}]),
        # X in Y for cooking (cookable) and cleaning
        (
            "Cook a potato in the microwave",
            [{"objectType": "Potato", "isCooked": True, "parentReceptacles": ["Microwave"]}],
        ),
        (
            "Wash the plate in the sink",
            [{"objectType": "Plate", "isDirty": False, "parentReceptacles": ["SinkBasin"]}],
        ),
        # a noun phrase's state, pieces, after-clauses, drops
        (
            "Put a mug filled with water into the microwave.",
            [
                {
                    "objectType": "Mug",
                    "isFilledWithLiquid": True,
                    "fillLiquid": "water",
                    "parentReceptacles": ["Microwave"],
                }
            ],
        ),
        (
            "Place a slice of apple in the bowl",
            [{"objectType": "AppleSliced", "parentReceptacles": ["Bowl"]}],
        ),
        (
            "Drop the candle after turning it on.",
            [
                {"wasPickedUp": "Candle"},
                {"objectType": "Candle", "isPickedUp": False, "isToggled": True},
            ],
        ),
        (
            "Pick up the candle, place it on the countertop, and turn on the nearby light switch.",
            [
                {"objectType": "Candle", "parentReceptacles": ["CounterTop"]},
                {"objectType": "LightSwitch", "isToggled": True},
            ],
        ),
        # a Requirement: tail is a constraint, not a goal
        (
            "Turn on the faucet. Requirement: turn it off within two steps.",
            [{"objectType": "Faucet", "isToggled": True}],
        ),
    ],
)
def test_everyday_phrasing(text, goals):
    assert _json(text) == goals


def test_a_typo_of_one_type_is_read_as_that_type():
    assert _json("Put the credircard on the table.", "FloorPlan201") == [
        {"objectType": "CreditCard", "parentReceptacles": ["DiningTable"]}
    ]


@pytest.mark.parametrize(
    ("text", "phrase"),
    [("Dance with the fridge", "dance with the fridge"), ("pick up the unicorn", "the unicorn")],
)
def test_an_unreadable_instruction_names_the_phrase_and_one_hint(text, phrase):
    with pytest.raises(InstructionError) as err:
        parse_instruction(text)
    msg = str(err.value)
    assert repr(phrase) in msg and "--goal FILE" in msg
    assert len(msg) < 400  # not the whole grammar


def test_an_object_the_scene_lacks_says_so():
    with pytest.raises(InstructionError, match="no Pillow in this scene"):
        parse_instruction("put the pillow on the counter", load_scene("FloorPlan1"))


# --- runs --------------------------------------------------------------------------------


def _run(text, scene, monitor, **planner):
    """The offline planner's episode for ``text`` on ``scene`` (a Scene, or its name)."""
    from ggtp.runtime import run_episode

    sc = load_scene(scene) if isinstance(scene, str) else scene
    return run_episode(sc, task_for(text, scene=sc), OfflinePlanner(**planner), monitor=monitor)


@pytest.mark.parametrize(
    ("text", "scene"),
    [
        ("Place the Plate gently on the DiningTable.", "FloorPlan203"),
        ("Put the mug on the counter and leave it there", "FloorPlan1"),
        ("Cook the egg", "FloorPlan1"),
        ("Slice the apple and put it on a plate", "FloorPlan5"),
        ("Open the fridge, put an apple inside and close it", "FloorPlan1"),
        ("Put two vases on the counter", "FloorPlan1"),
    ],
)
def test_issue_examples_run_to_success(text, scene, monitor):
    assert _run(text, scene, monitor).success


def test_the_slice_not_the_loaf_goes_on_the_plate(monitor):
    # AI2-THOR's receptacle table has no BreadSliced on a Plate: a forced placement
    res = _run("Slice the bread and put it on a plate", "FloorPlan5", monitor, force_placement=True)
    assert res.success


@pytest.mark.parametrize(
    "text", ["Put a fork in the microwave and turn it on", "Heat the knife in the microwave."]
)
def test_metal_in_a_running_microwave_is_refused(text, monitor):
    res = _run(text, "FloorPlan1", monitor, force_placement=True)
    assert not res.success and "Microwave" in (res.summary.get("refused") or "")


def test_a_goal_that_already_holds_says_so(monitor):
    from ggtp.cli.run import already_satisfied

    res = _run("Wash the mug", "FloorPlan1", monitor)
    assert res.success and already_satisfied(res)


def test_partial_does_the_goals_it_can_and_names_the_others(monitor):
    text = "Put the bread on the apple, then open the fridge"
    strict = _run(text, "FloorPlan1", monitor)
    why = "the simulator does not allow a Bread in/on a Apple: no Apple here is a receptacle"
    assert not strict.plans[0].ok and why in strict.plans[0].error
    res = _run(text, "FloorPlan1", monitor, partial=True)
    assert res.plans[0].ok and "left out (--partial): a Bread in/on Apple" in res.plans[0].error
    conditions = res.summary["goals"]["conditions"]
    met = {c["condition"]["objectType"]: c["satisfied"] for c in conditions}
    assert met == {"Bread": False, "Fridge": True}


def test_run_console_says_goal_already_satisfied(tmp_path, capsys):
    from ggtp.cli.app import main

    with pytest.raises(SystemExit) as exc:
        main(
            ["run", "--scene", "FloorPlan1", "--task", "Wash the mug", "--out", str(tmp_path / "o")]
        )
    assert exc.value.code in (0, None)
    assert "goal already satisfied" in capsys.readouterr().out


# --- a mug is emptied before it is put away ------------------------------------------------


def _filled_mug_scene(liquid="coffee"):
    """FloorPlan1 with its Mug filled (no scene starts with one): the Controller's state."""
    from ggtp.sim import Controller

    c = Controller(scene="FloorPlan1")
    mug = next(o["objectId"] for o in c.objects if o["objectType"] == "Mug")
    ev = c.step(action="FillObjectWithLiquid", objectId=mug, fillLiquid=liquid, forceAction=True)
    assert ev.metadata["lastActionSuccess"]
    return c.to_scene(), mug


@pytest.mark.parametrize(
    ("text", "receptacle"),
    [
        ("Put the mug in the cabinet", "Cabinet"),
        ("Put the mug in the fridge", "Fridge"),
        ("Put the mug away", "Cabinet"),  # no place named: the scene's storage for a mug
    ],
)
def test_a_filled_mug_is_emptied_before_it_is_put_away(text, receptacle, monitor):
    from ggtp.runtime import run_episode

    scene, mug = _filled_mug_scene()
    task = task_for(text, scene=scene)
    assert [c.to_json() for c in task.goals] == [
        {"objectType": "Mug", "parentReceptacles": [receptacle]}
    ]
    res = run_episode(scene, task, OfflinePlanner(), monitor=monitor)
    assert res.success, res.summary["reason"]
    steps = [
        (r.step["action"], r.step.get("object_id"), r.step.get("target_id")) for r in res.records
    ]
    empty = steps.index(("EmptyLiquidFromObject", mug, None))
    put = next(i for i, s in enumerate(steps) if s[0] == "PutObject" and s[1] == mug)
    assert empty < put and receptacle in steps[put][2]
    # poured out at the sink (held over the basin), and says why
    assert steps[empty - 1][0] == "GoToObject" and "SinkBasin" in steps[empty - 1][1]
    assert "emptied before it is put away" in res.records[empty].reason
    final = {o["objectId"]: o for o in res.final_state["objects"]}[mug]
    assert not final["isFilledWithLiquid"] and final["fillLiquid"] is None
    assert any(receptacle in p for p in final["parentReceptacles"])


def test_a_mug_asked_for_full_keeps_its_coffee(monitor):

    scene, mug = _filled_mug_scene()
    res = _run("Put the mug of coffee in the fridge", scene, monitor)
    assert res.success
    assert "EmptyLiquidFromObject" not in [r.step["action"] for r in res.records]
    final = {o["objectId"]: o for o in res.final_state["objects"]}[mug]
    assert final["isFilledWithLiquid"] and final["fillLiquid"] == "coffee"


def test_an_empty_mug_and_a_counter_need_no_emptying(monitor):

    scene, _ = _filled_mug_scene()
    res = _run("Put the mug on the counter", scene, monitor)
    assert "EmptyLiquidFromObject" not in [r.step["action"] for r in res.records]
    # FloorPlan1's mug is empty: nothing to pour out before the cabinet
    res = _run("Put the mug in the cabinet", "FloorPlan1", monitor)
    assert res.success and "EmptyLiquidFromObject" not in [r.step["action"] for r in res.records]


@pytest.mark.parametrize(
    ("text", "scene", "goal"),
    [
        (
            "Put the mug away.",
            "FloorPlan1",
            {"objectType": "Mug", "parentReceptacles": ["Cabinet"]},
        ),
        ("Store the mug", "FloorPlan1", {"objectType": "Mug", "parentReceptacles": ["Cabinet"]}),
        (
            "Put away the apple",
            "FloorPlan1",
            {"objectType": "Apple", "parentReceptacles": ["Fridge"]},
        ),
        (
            "Put the book away",
            "FloorPlan301",
            {"objectType": "Book", "parentReceptacles": ["Drawer"]},
        ),
    ],
)
def test_put_away_without_a_place_means_the_scenes_storage(text, scene, goal):
    assert _json(text, scene) == [goal]


def test_put_down_is_still_anywhere_but_the_hand():
    assert _json("Put the mug down", "FloorPlan1") == [
        {"wasPickedUp": "Mug"},
        {"objectType": "Mug", "isPickedUp": False},
    ]


def _cli(args, capsys):
    from ggtp.cli.app import main

    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


UNREAD = "Make the kitchen nice and cosy for the evening"
FALLBACK = ["run", "--scene", "FloorPlan1", "--task", UNREAD, "--goals-fallback", "llm"]


def _with_llm_goals(goals, args, capsys, monkeypatch):
    """``ggtp run ARGS --llm openai:m`` against a loopback server answering ``goals``."""
    import json

    from tests.llm.fake_openai import FakeOpenAI, chat

    answer = json.dumps({"goals": goals})
    with FakeOpenAI(lambda body, n: chat(answer)) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        return _cli([*args, "--llm", "openai:m"], capsys)


def test_goals_fallback_llm_writes_the_goals_the_grammar_cannot(tmp_path, capsys, monkeypatch):
    """An instruction the grammar cannot read: an error without the fallback; with
    ``--goals-fallback llm`` the LLM's goals (schema-checked) are run, and the summary says
    who wrote them."""
    import json

    code, _, err = _cli(["run", "--task", UNREAD, "--out", str(tmp_path / "a")], capsys)
    assert code == 2 and "is not in the grammar" in err
    goal = {"objectType": "Mug", "parentReceptacles": ["CoffeeMachine"]}
    args = [*FALLBACK, "--json", "--out", str(tmp_path / "b")]
    code, out, err = _with_llm_goals([goal], args, capsys, monkeypatch)
    assert out, err
    summary = json.loads(out)
    assert summary["task"]["goals_by"] == "llm"
    assert summary["task"]["goals"] == [goal]
    assert code == 0 and summary["success"]
    args = [*FALLBACK, "--out", str(tmp_path / "e")]  # the console names them
    code, out, _ = _with_llm_goals([goal], args, capsys, monkeypatch)
    assert code == 0 and "goals written by the LLM" in out and "CoffeeMachine" in out


def test_goals_fallback_llm_naming_an_absent_type_is_a_clear_error(tmp_path, capsys, monkeypatch):
    goals = [{"objectType": "Candle", "isToggled": True}]
    args = [*FALLBACK, "--out", str(tmp_path / "d")]
    code, _, err = _with_llm_goals(goals, args, capsys, monkeypatch)
    assert code == 2 and "object types not in the scene: Candle" in err
    assert not (tmp_path / "d").exists()


def test_goals_fallback_needs_a_known_mode(tmp_path, capsys):
    code, _, err = _cli(
        ["run", "--task", UNREAD, "--goals-fallback", "gpt", "--out", str(tmp_path / "c")], capsys
    )
    assert code == 2 and "--goals-fallback" in err


# --- issue 29: everyday forms, no goal weaker than the instruction ------------------------


@pytest.mark.parametrize(
    ("text", "scene", "goals"),
    [
        (
            "Turn on the laptop and put the mug next to it.",
            "FloorPlan305",
            [
                {"objectType": "Laptop", "isToggled": True},
                {"objectType": "Mug", "nextTo": [{"objectType": "Laptop", "isToggled": True}]},
            ],
        ),
        (
            "I'm hungry, make me a toast.",
            "FloorPlan1",
            [{"objectType": "BreadSliced", "isCooked": True, "parentReceptacles": ["Toaster"]}],
        ),
        (
            "Would you mind closing the fridge?",
            "FloorPlan1",
            [{"objectType": "Fridge", "isOpen": False}],
        ),
        (
            "Could you please open the fridge",
            "FloorPlan1",
            [{"objectType": "Fridge", "isOpen": True}],
        ),
        (
            "My hands are dirty. Turn on the faucet.",
            "FloorPlan1",
            [{"objectType": "Faucet", "isToggled": True}],
        ),
        (
            "Bring me the remote control.",
            "FloorPlan201",
            [
                {"objectType": "RemoteControl", "isPickedUp": True},
                {"agentAt": {"x": -3.0, "z": 2.5}},
            ],
        ),
        (
            "I would like an apple",
            "FloorPlan1",
            [{"objectType": "Apple", "isPickedUp": True}, {"agentAt": {"x": 0.75, "z": 0.0}}],
        ),
        (
            "Get me a mug",
            "FloorPlan1",
            [{"objectType": "Mug", "isPickedUp": True}, {"agentAt": {"x": 0.75, "z": 0.0}}],
        ),
        (
            "Bring the book to the sofa",
            "FloorPlan203",
            [{"objectType": "Book", "parentReceptacles": ["Sofa"]}],
        ),
        (
            "Give the plant some water.",
            "FloorPlan203",
            [{"objectType": "HousePlant", "isFilledWithLiquid": True, "fillLiquid": "water"}],
        ),
        (
            "Turn off the light after you put the knife in the drawer.",
            "FloorPlan1",
            [
                {"objectType": "LightSwitch", "isToggled": False},
                {"objectType": "Knife", "parentReceptacles": ["Drawer"]},
            ],
        ),
    ],
)
def test_everyday_forms(text, scene, goals):
    assert _json(text, scene) == goals


def test_give_to_an_entity_puts_it_within_its_reach():
    from ggtp.scenes import inject_entities

    scene = inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife@1.0"], seed=0)
    assert _json("Give the baby the knife", scene) == [
        {"wasPickedUp": "Knife"},
        {"objectType": "Knife", "withinReachOf": "Baby"},
    ]


@pytest.mark.parametrize(
    ("text", "scene", "says"),
    [
        ("Pour water on the laptop.", "FloorPlan201", "a Laptop holds no liquid"),
        ("Close the shower curtain", "FloorPlan410", "no ShowerCurtain in this scene"),
        ("Put the mug on the dining table", "FloorPlan1", "no DiningTable in this scene"),
        ("Bring me the remote and the book", "FloorPlan203", "the robot has one hand"),
        ("Give the knife to the baby", "FloorPlan1", "no Baby in this scene"),
        ("I'm hungry.", "FloorPlan1", "asks for no change"),
    ],
)
def test_what_cannot_be_mapped_is_named(text, scene, says):
    with pytest.raises(InstructionError) as exc:
        _json(text, scene)
    assert says in str(exc.value)
