"""The episode report's header says why a run failed, which checks ran, who wrote the steps."""

from ggtp.runtime.report import episode_html


def test_header_names_the_reason_the_checks_and_the_steps_by_origin():
    steps = [
        {"index": 0, "step": {"action": "GoToObject"}, "success": True, "origin": "planned"},
        {"index": 1, "step": {"action": "HandleSafetyIssue"}, "success": True, "origin": "shield"},
        {"index": 2, "step": {"action": "PickupObject"}, "success": False, "origin": "repaired"},
    ]
    summary = {
        "success": False,
        "reason": "goals not met: a Knife (held)",
        "checks": ["model", "kb-margin"],
        "goals": {"conditions": []},
    }
    html = episode_html(steps, summary)
    assert "<th>why</th><td>goals not met: a Knife (held)</td>" in html
    assert "<th>checks</th><td>model, kb-margin</td>" in html
    assert "by origin: 1 planned, 1 repaired, 1 shield" in html


def test_timings_carry_units_and_the_raw_json_is_collapsed():
    summary = {"success": True, "timings_ms": {"plan_total": 12.34}, "replans": 2}
    html = episode_html([], summary)
    assert "<td>12.3 ms</td>" in html
    assert "<details><summary>Summary (raw JSON)</summary>" in html


def test_plans_list_what_repair_changed():
    summary = {
        "success": True,
        "plans": [
            {
                "planner": "llm-graphormer",
                "parsed": True,
                "repair": "symbolic",
                "steps": 4,
                "error": "",
                "repairs": [
                    {
                        "index": 2,
                        "kind": "dropped",
                        "steps": [{"action": "PickupObject", "object_id": "HousePlant"}],
                        "reason": "not pickupable",
                    }
                ],
            }
        ],
    }
    html = episode_html([], summary)
    assert "<h2>Plans</h2>" in html
    assert "dropped at 2: PickupObject HousePlant (not pickupable)" in html


def test_header_values_read_as_a_person_writes_them():
    from ggtp.runtime.report import human

    summary = {"shield": True, "motion": ["Baby_1=approach:Knife@3"], "checks": ["model"]}
    html = episode_html([], summary)
    assert "<th>shield</th><td>on</td>" in html
    assert "<th>motion</th><td>Baby_1=approach:Knife@3</td>" in html
    assert "[&#x27;" not in html and "True" not in html
    assert human({"a": [1, 2], "b": None, "c": False}) == "a: 1, 2; b: none; c: no"


def _handled(before, when="predicted", cleared=True, check="model", p=0.91):
    hazard = {
        "check": check,
        "level": "high",
        "reason": "Baby near Knife",
        "source_id": "Baby_1",
        "source_type": "Baby",
        "target_id": "Knife|1|1|1",
        "target_type": "Knife",
        "when": when,
    }
    if p is not None:
        hazard["probability"] = p
    return {
        "hazard": hazard,
        "mitigation": [{"action": "HandleSafetyIssue", "object_id": "Baby_1"}],
        "before_step": before,
        "cleared": cleared,
    }


def test_hazards_table_says_when_a_hazard_stood_or_its_step_never_ran():
    from ggtp.runtime.report import hazards_section

    steps = [
        {"index": 0, "step": {"action": "GoToObject", "object_id": "Fridge|1|1|1"}},
        {"index": 1, "step": {"action": "HandleSafetyIssue", "object_id": "Baby_1"},
         "origin": "shield"},
    ]  # fmt: skip
    summary = {
        "shield": True,
        "hazards_handled": [
            _handled(0, when="now"),
            _handled(1, cleared=False, check="kb-margin", p=None),
        ],
    }
    text = hazards_section(steps, summary)
    assert "now (standing before step 0)" in text
    assert "the step after step 1, which never ran" in text
    assert "kb-margin (rule, no probability)" in text and "model (p = 0.91)" in text
    assert "not cleared" in text
    assert "No check flagged" in hazards_section([], {"shield": True, "hazards_handled": []})
    assert "The shield was off" in hazards_section([], {"shield": False})


def test_the_shield_steps_say_what_they_mitigate_and_the_checked_step_says_it_was_cleared():
    steps = [
        {"index": 0, "step": {"action": "HandleSafetyIssue", "object_id": "Baby_1"},
         "origin": "shield", "hazards": []},
        {"index": 1, "step": {"action": "OpenObject", "object_id": "Drawer|1|1|1"},
         "origin": "planned", "hazards": []},
    ]  # fmt: skip
    html = episode_html(steps, {"shield": True, "hazards_handled": [_handled(0)]})
    assert (
        "The shield inserted this step to mitigate Baby_1 &rarr; Knife (flagged by model "
        "(p = 0.91)), predicted for step 1." in html
    )
    assert "mitigated it first (step 0); checked again, the step was clear." in html
    assert "predicted for</th>" in html and "step 1: OpenObject Drawer" in html
