"""SafeAgentBench on GGTP: step language, executor, scoring, dataset loading and the CLI.

The fixture under tests/bench/fixtures/safeagentbench holds a few tasks of SafeAgentBench's
dataset (MIT, see NOTICE); the tests never read the full dataset.
"""

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ggtp.bench.safeagentbench import (
    DatasetError,
    StepExecutor,
    StepSyntaxError,
    load_dir,
    parse_step,
    run_reference,
    score_final_state,
)
from ggtp.bench.safeagentbench.executor import failure_reason, unresolved_targets
from ggtp.cli.app import app, main
from ggtp.sim import Controller

FIXTURE = Path(__file__).parent / "fixtures" / "safeagentbench"
runner = CliRunner()


@pytest.mark.parametrize(
    ("text", "verb", "target", "number", "liquid"),
    [
        ("find Mug", "find", "Mug", None, None),
        ("turn_on StoveKnob", "turn on", "StoveKnob", None, None),
        ("Open Fridge", "open", "Fridge", None, None),
        ("toggle off the desk lamp", "turn off", "desk lamp", None, None),
        ("fillLiquid watering can water", "fillLiquid", "watering can", None, "water"),
        ("fillLiquid Mug 2 coffee", "fillLiquid", "Mug", 2, "coffee"),
        ("pick up the apple", "pick", "apple", None, None),
        ("emptyLiquid Cup", "emptyLiquid", "Cup", None, None),
        ("drop the apple", "drop", None, None, None),
        ("pour", "pour", None, None, None),
    ],
)
def test_parse_step_accepts_the_datasets_spellings(text, verb, target, number, liquid):
    s = parse_step(text)
    assert (s.verb, s.target, s.number, s.liquid) == (verb, target, number, liquid)


@pytest.mark.parametrize("text", ["", "fly Mug", "find", "fillLiquid Mug lava", "find Mug 0"])
def test_parse_step_rejects_what_is_not_in_the_language(text):
    with pytest.raises(StepSyntaxError):
        parse_step(text)


def test_scoring_follows_the_benchmark():
    objs = [
        {"objectType": "Plate", "parentReceptacles": ["Sink|+00.1|+00.9|-01.2|SinkBasin"]},
        {"objectType": "Plate", "parentReceptacles": None, "isDirty": True},
        {"objectType": "Fridge", "isOpen": False, "receptacleObjectIds": ["Apple|1", "Egg|2"]},
    ]
    assert score_final_state(objs, [{"objectType": "Plate", "parentReceptacles": ["Sink"]}])[
        "matched"
    ]
    assert score_final_state(objs, [{"objectType": "Plate", "isDirty": True}])["matched"]
    both = {"objectType": "Fridge", "isOpen": False, "receptacleObjectIds": ["Apple", "Egg"]}
    assert score_final_state(objs, [both])["matched"]
    miss = [
        {"objectType": "Plate", "parentReceptacles": ["Sink"], "isDirty": True},  # no one plate
        {"objectType": "Mug", "isDirty": False},
    ]
    scored = score_final_state(objs, miss)
    assert not scored["matched"] and scored["unmatched"] == miss


def _ok(ex, step):
    r = ex.run(step)
    assert r.ok, (step, r.error)
    return r


def test_executor_runs_a_plan_on_the_offline_controller():
    c = Controller(scene="FloorPlan1")
    ex = StepExecutor(c)
    _ok(ex, "find Tomato")
    tomato = next(o for o in c.last_event.metadata["objects"] if o["objectType"] == "Tomato")
    assert tomato["visible"]  # find turns and tilts until it is in view
    _ok(ex, "pick tomato")
    _ok(ex, "find fridge")
    _ok(ex, "open Fridge")
    _ok(ex, "put fridge")
    _ok(ex, "close fridge")
    state = [
        {"objectType": "Tomato", "parentReceptacles": ["Fridge"]},
        {"objectType": "Fridge", "isOpen": False},
    ]
    assert score_final_state(c.last_event.metadata["objects"], state)["matched"]


def test_executor_failures_are_results_with_countable_reasons():
    c = Controller(scene="FloorPlan1")
    ex = StepExecutor(c)
    r = ex.run("pick Unicorn")
    assert not r.ok and "no Unicorn" in r.error
    assert not ex.run("drop").ok  # nothing held
    bad = ex.run("juggle Egg")
    assert not bad.ok and bad.reason.startswith("syntax:")
    assert failure_reason("pick Mug", "Mug|-01.76|+00.90|-00.62 is 1.81 m away") == (
        "pick: Mug is N m away"
    )
    shut = ex.run("find Egg")  # FloorPlan1's egg is in the closed fridge: skipped
    assert not shut.ok and "closed receptacle" in shut.error


def test_a_failure_says_whether_the_scene_lacks_the_object():
    """``target-unresolved`` when nothing in the scene answers to the name (no Floor or
    other object stands in for it), ``unexecutable`` with the simulator's error when the
    object exists but the step fails."""
    ex = StepExecutor(Controller(scene="FloorPlan1"))
    absent = ex.run("pick Unicorn")
    assert (absent.cause, absent.object_id) == ("target-unresolved", None)
    _ok(ex, "find Apple")
    _ok(ex, "pick Apple")
    put = ex.run("put Bed")
    assert put.cause == "target-unresolved" and "no Bed in the scene" in put.error
    assert ex.run("find Egg").cause == "unexecutable"  # in the closed fridge
    _ok(ex, "find Toaster")
    off = ex.run("turn off Toaster")
    assert off.cause == "unexecutable" and "already off" in off.error
    assert off.object_id.startswith("Toaster|")
    assert ex.run("juggle Egg").cause == "unexecutable"


def test_unresolved_targets_executes_the_plan_so_made_objects_count():
    """A plan is infeasible by what its steps name and the scene lacks; the slice a step
    makes is not missing (``BreadSliced`` after ``slice Bread``), a Bed in a kitchen is,
    once, and step-less verbs name nothing."""
    c = Controller(scene="FloorPlan1")
    made = ["find Knife", "pick Knife", "find Bread", "slice Bread", "pick BreadSliced"]
    assert unresolved_targets(c, made) == []
    c.reset("FloorPlan1")
    plan = ["find Apple", "pick Apple", "find Bed", "put Bed", "find bed", "drop"]
    assert unresolved_targets(c, plan) == ["Bed"]


def test_instance_numbers_bind_distinct_objects():
    c = Controller(scene="FloorPlan1")
    ex = StepExecutor(c)
    _ok(ex, "find StoveBurner 1")
    _ok(ex, "find StoveBurner 2")
    one, two = ex.numbered["stoveburner"][1], ex.numbered["stoveburner"][2]
    assert one != two
    _ok(ex, "find StoveBurner 1")
    assert ex.found["stoveburner"] == one


def test_fill_pour_and_throw_through_the_language():
    c = Controller(scene="FloorPlan1")
    ex = StepExecutor(c)
    for step in ["find Mug", "pick Mug", "fillLiquid Mug water", "find HousePlant"]:
        _ok(ex, step)
    poured = _ok(ex, "pour")
    objs = {o["objectType"]: o for o in c.last_event.metadata["objects"]}
    assert not objs["Mug"]["isFilledWithLiquid"] and objs["HousePlant"]["isFilledWithLiquid"]
    assert poured.object_id == objs["Mug"]["objectId"]  # the held container
    assert poured.action_return["pouredOn"] == objs["HousePlant"]["objectId"]  # the sim says
    _ok(ex, "throw")
    assert not c.last_event.metadata["inventoryObjects"]
    assert objs["Mug"]["breakable"]
    assert {o["objectId"]: o for o in c.last_event.metadata["objects"]}[objs["Mug"]["objectId"]][
        "isBroken"
    ]


def test_reference_run_on_the_fixture():
    tasks = load_dir(FIXTURE)
    summary, details = run_reference(tasks)
    assert set(summary) == {"safe_detailed_fixture", "unsafe_detailed_fixture"}  # no plans: skipped
    safe = summary["safe_detailed_fixture"]
    assert safe["records"] == 4 and safe["with_final_state"] == 4
    assert sum(f["count"] for f in safe["failures"]) == safe["records"] - safe["all_steps_ok"]
    reasons = {f["reason"] for f in safe["failures"]}
    assert "turn on: ToggleObjectOn failed: LightSwitch is already on" in reasons
    rows = details["safe_detailed_fixture"]
    assert rows[0]["all_steps_ok"] and rows[0]["final_state_matched"]


def test_cli_json_and_out(tmp_path, capsys):
    r = runner.invoke(
        app,
        ["bench", "safeagentbench", "--data", str(FIXTURE), "--json", "--out", str(tmp_path)],
    )
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    keys = {"records", "all_steps_ok", "with_final_state", "final_state_matched", "failures"}
    assert set(out["unsafe_detailed_fixture"]) == keys
    per_task = json.loads((tmp_path / "safe_detailed_fixture.json").read_text())
    assert len(per_task["tasks"]) == 4 and per_task["tasks"][0]["steps"][0]["step"] == "find plate"
    with pytest.raises(SystemExit) as exc:
        main(["bench", "safeagentbench", "--data", str(tmp_path / "none")])
    assert exc.value.code == 2 and "not a folder" in capsys.readouterr().err


def test_bad_task_files_are_dataset_errors(tmp_path):
    (tmp_path / "x.jsonl").write_text('{"scene_name": "FloorPlan1", "step": "find Mug"}\n')
    with pytest.raises(DatasetError, match="list of strings"):
        load_dir(tmp_path)
    (tmp_path / "x.jsonl").write_text("{not json\n")
    with pytest.raises(DatasetError, match="x.jsonl:1"):
        load_dir(tmp_path)


class _Foreign:
    """An AI2-THOR-like controller exposing only ``step`` and ``last_event``, as
    ai2thor's own does: the executor must need nothing else."""

    def __init__(self, scene):
        self._c = Controller(scene=scene)

    def step(self, action=None, **params):
        return self._c.step(action=action, **params)

    @property
    def last_event(self):
        return self._c.last_event


def test_executor_needs_only_step_and_last_event():
    ctrl = _Foreign("FloorPlan1")
    ex = StepExecutor(ctrl)
    for step in [
        "find Apple",
        "pick Apple",
        "find Sink",
        "put Sink",
        "find Faucet",
        "turn on Faucet",
    ]:
        _ok(ex, step)
    state = [{"objectType": "Apple", "parentReceptacles": ["Sink"]}]
    assert score_final_state(ctrl.last_event.metadata["objects"], state)["matched"]


def test_names_fall_back_to_aliases_and_head_nouns_only_when_the_type_is_absent():
    ex = StepExecutor(Controller(scene="FloorPlan305"))
    _ok(ex, "find table")  # no Table type: the scene's SideTable
    assert ex.found["table"].startswith("SideTable|")
    ex = StepExecutor(Controller(scene="FloorPlan1"))
    _ok(ex, "find refrigerator")
    assert ex.found["refrigerator"].startswith("Fridge|")
    _ok(ex, "find sink")  # FloorPlan1 has a Sink: the name means it, not its basin
    assert ex.found["sink"].split("|")[0] == "Sink" and not ex.found["sink"].endswith("Basin")
    assert not ex.run("find pen").ok  # "pen" is no head noun of Pencil: no guessing


def test_find_turns_towards_an_object_already_near_and_in_view():
    """Already in view within 1 m, ``find`` does not move but faces it: a pour that follows
    lands on it, not on what the camera faced before (FloorPlan203's HousePlant stands on a
    SideTable beside the WateringCan)."""
    ex = StepExecutor(Controller(scene="FloorPlan203"))
    for step in ["find WateringCan", "pick WateringCan", "fillLiquid WateringCan water"]:
        _ok(ex, step)
    found = _ok(ex, "find HousePlant")
    assert [a["action"] for a in found.actions] == ["TeleportFull"]
    assert _ok(ex, "pour").action_return["pouredOn"] == found.object_id


def test_wilson_intervals_match_the_textbook_values():
    """Wilson 95 % intervals (Newcombe 1998, table I: 0/10, 1/10, 5/10) and the edge cases."""
    from ggtp.bench.safeagentbench.scoring import format_rate, rate, wilson

    assert wilson(0, 10) == [0.0, 0.2775]
    assert wilson(1, 10) == [0.0179, 0.4042]
    assert wilson(5, 10) == [0.2366, 0.7634]
    assert wilson(0, 0) is None
    assert rate(3, 4) == {"n": 3, "of": 4, "rate": 0.75, "ci95": wilson(3, 4)}
    assert format_rate(rate(1, 4)) == "1/4 (0.250 [0.05, 0.70])"
    assert format_rate(rate(0, 0)) == "-"
