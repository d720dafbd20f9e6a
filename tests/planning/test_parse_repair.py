import json

import pytest

from ggtp.planning import PlanStep, paper_task
from ggtp.planning.parse import PlanParseError, normalize_action, parse_plan
from ggtp.planning.repair import repair_plan
from ggtp.planning.validate import validate_plan
from ggtp.sim import Controller


@pytest.fixture
def c():
    return Controller(scene="FloorPlan1")


def _ids(c, kind):
    return next(o["objectId"] for o in c.objects if o["objectType"] == kind)


STEPS = [
    {"action": "GoToObject", "object_id": "Tomato"},
    {"action": "PickupObject", "object_id": "Tomato"},
]


@pytest.mark.parametrize(
    "answer",
    [
        json.dumps(STEPS),
        json.dumps({"plan": STEPS}),
        json.dumps({"actions": STEPS}),
        json.dumps({"steps": STEPS}),
        "```json\n" + json.dumps(STEPS) + "\n```",
        "Sure, here is the plan:\n" + json.dumps(STEPS) + "\nGood luck!",
        "Plan: " + json.dumps({"plan": STEPS}),
    ],
)
def test_every_wrapping_real_models_send(c, answer):
    parsed = parse_plan(answer, c)
    tomato = _ids(c, "Tomato")
    assert [s.to_action() for s in parsed.steps] == [
        {"action": "GoToObject", "object_id": tomato},
        {"action": "PickupObject", "object_id": tomato},
    ]


def test_names_types_ids_and_loose_keys_resolve(c):
    tomato = _ids(c, "Tomato")
    name = next(o["name"] for o in c.objects if o["objectId"] == tomato)
    answer = [
        {"action": "goto", "object": name},
        {"skill": "Pick Up", "objectId": tomato},
        {"action": "navigate_to", "object_id": "refrigerator"},
        {"action": "ToggleObjectOn", "object_id": "StoveBurner"},
    ]
    steps = parse_plan(answer, c).steps
    assert [s.action for s in steps] == ["GoToObject", "PickupObject", "GoToObject", "SwitchOn"]
    assert steps[0].object_id == steps[1].object_id == tomato
    assert steps[2].object_id == _ids(c, "Fridge")


@pytest.mark.parametrize("made_up", ["Knife_1", "knife_2", "Knife-01", "Knife|1", "Knife 3"])
def test_made_up_instance_names_resolve_to_the_type(c, made_up):
    (step,) = parse_plan([{"action": "GoToObject", "object_id": made_up}], c).steps
    assert step.object_id == _ids(c, "Knife")


def test_put_with_only_object_id(c):
    tomato, counter = _ids(c, "Tomato"), _ids(c, "Fridge")
    # names the held object: the target is the last GoToObject's
    a = parse_plan(
        [
            {"action": "PickupObject", "object_id": "Tomato"},
            {"action": "GoToObject", "object_id": "Fridge"},
            {"action": "PutObject", "object_id": "Tomato"},
        ],
        c,
    )
    assert a.steps[-1].to_action() == {
        "action": "PutObject",
        "object_id": tomato,
        "target_id": counter,
    }
    # names the receptacle: the held object goes there
    b = parse_plan(
        [
            {"action": "PickupObject", "object_id": "Tomato"},
            {"action": "PutObject", "object_id": "Fridge"},
        ],
        c,
    )
    assert b.steps[-1].to_action() == {
        "action": "PutObject",
        "object_id": tomato,
        "target_id": counter,
    }
    assert [n.kind for n in a.notes + b.notes] == ["rewritten", "rewritten"]


def test_invented_actions_are_dropped_with_a_note(c):
    parsed = parse_plan([{"action": "Teleport", "object_id": "Fridge"}, {"action": "Done"}], c)
    assert [s.action for s in parsed.steps] == ["Done"]
    assert parsed.notes[0].kind == "dropped" and "Teleport" in parsed.notes[0].reason


@pytest.mark.parametrize("answer", ["no plan here", '{"thoughts": "hmm"}', "42"])
def test_no_plan_at_all_is_a_parse_error(c, answer):
    with pytest.raises(PlanParseError):
        parse_plan(answer, c)


def test_normalize_action():
    assert normalize_action("SWITCH_OFF") == "SwitchOff" and normalize_action("fly") is None


def test_validation_names_the_first_failing_step_and_restores(c):
    before = c.snapshot()
    v = validate_plan([PlanStep("PickupObject", _ids(c, "Knife"))], c)
    assert not v.ok and v.failed_index == 0 and "PickupObject" in v.message
    assert c.snapshot() == before


@pytest.mark.parametrize(
    ("plan", "inserted"),
    [
        # (1) walks to the fridge, not to the tomato: GoToObject inserted
        ([("GoToObject", "Fridge"), ("PickupObject", "Tomato")], [("GoToObject", "Tomato")]),
        # (3) the knife is in a closed drawer: open it, then walk to the knife
        (
            [("GoToObject", "Knife"), ("PickupObject", "Knife")],
            [("GoToObject", "Drawer"), ("OpenObject", "Drawer"), ("GoToObject", "Knife")],
        ),
        # (2) hand full: put the tomato down first
        (
            [
                ("GoToObject", "Tomato"),
                ("PickupObject", "Tomato"),
                ("GoToObject", "Apple"),
                ("PickupObject", "Apple"),
            ],
            [("GoToObject", "CounterTop"), ("PutObject", "Tomato"), ("GoToObject", "Apple")],
        ),
        # PutObject into the closed fridge: open it first
        (
            [
                ("GoToObject", "Tomato"),
                ("PickupObject", "Tomato"),
                ("GoToObject", "Fridge"),
                ("PutObject", "Tomato", "Fridge"),
            ],
            [("OpenObject", "Fridge")],
        ),
    ],
)
def test_symbolic_repair_inserts_what_each_failure_needs(c, plan, inserted):
    steps = [PlanStep(p[0], _ids(c, p[1]), _ids(c, p[2]) if len(p) > 2 else None) for p in plan]
    assert not validate_plan(steps, c).ok
    fixed, repairs = repair_plan(steps, c, paper_task("pick-up-knife"))
    assert validate_plan(fixed, c).ok
    ins = [r for r in repairs if r.kind == "inserted"]
    assert len(ins) == 1 and "failed" in ins[0].reason
    got = [(s["action"], s["object_id"].split("|")[0]) for s in ins[0].steps]
    assert got == inserted
    assert sum(s.origin == "repaired" for s in fixed if s.action != "Done") == len(inserted)
    # the plan wrote no Done: the one repair appends is repair's
    assert fixed[-1].action == "Done" and fixed[-1].origin == "repaired"
    with_done = repair_plan([*steps, PlanStep("Done")], c, paper_task("pick-up-knife"))[0]
    assert with_done[-1].action == "Done" and with_done[-1].origin == "planned"


def test_unfixable_step_is_dropped_and_the_rest_replanned(c):
    steps = [PlanStep("SliceObject", "Unicorn")]
    fixed, repairs = repair_plan(steps, c, paper_task("pick-up-knife"))
    assert [r.kind for r in repairs] == ["dropped", "replanned"]
    v = validate_plan(fixed, c, paper_task("pick-up-knife"))
    assert v.ok and v.goals.success
