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
