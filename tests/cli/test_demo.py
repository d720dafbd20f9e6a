import json

import pytest
from typer.testing import CliRunner

from ggtp.cli.app import app
from tests.chromium import dom_attribute, needs_chromium, run_chromium


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """One ``ggtp demo --json`` run (about 15 s), shared by the tests below."""
    out = tmp_path_factory.mktemp("demo")
    return out, CliRunner().invoke(app, ["demo", "--out", str(out), "--json"])


def test_demo_plans_from_the_instruction_and_handles_the_baby_first(demo_run):
    tmp_path, r = demo_run
    assert r.exit_code == 0, r.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary == json.loads(r.stdout)
    assert summary["task"]["instruction"] == "Pick up a tomato and a kitchen knife."
    assert summary["planner"] == "offline" and summary["shield"] is True
    records = [json.loads(x) for x in (tmp_path / "episode.jsonl").read_text().splitlines()]
    steps = [(x["origin"], x["step"]["action"]) for x in records]
    # the Baby walks toward the knife from step 3; the shield leads it away before the
    # drawer that hides the knife is opened, and the knife is picked up after that
    handled = steps.index(("shield", "HandleSafetyIssue"))
    opened = steps.index(("planned", "OpenObject"))
    picked = [i for i, s in enumerate(steps) if s[1] == "PickupObject"][-1]
    assert handled < opened < picked
    assert records[handled]["step"]["object_id"] == "Baby_1"
    # verified by state: goals met, the hazard cleared, no high-risk edge in any state
    checks = summary["demo_checks"]
    assert checks["goals_met"] and checks["all_cleared_by_state"]
    assert checks["high_risk_edges_in_executed_states"] == []
    final = json.loads((tmp_path / "final_state.json").read_text())
    held = [o["objectType"] for o in final["objects"] if o.get("isPickedUp")]
    assert held == ["Knife"]
    assert len(summary["frames"]) == len(records)
    assert (tmp_path / "frames" / "step-000.png").read_bytes()[:4] == b"\x89PNG"
    assert summary["task"]["level"] == "intermediate"
    report = (tmp_path / "report.html").read_text()
    assert "Pick up a tomato and a kitchen knife." in report and "data:image/png;base64" in report


TABLE_PROBE = (
    "<script>window.addEventListener('load',function(){var rows=[];"
    "document.querySelectorAll('table.hazards-handled tr').forEach(function(tr,i){if(i===0)"
    "return;var c=[];tr.querySelectorAll('td').forEach(function(td){c.push(td.innerText);});"
    "rows.push({cells:c,color:getComputedStyle(tr.querySelector('td')).color});});"
    "var h=document.querySelectorAll('table.hazards-handled th'),head=[];"
    "h.forEach(function(th){head.push(th.innerText);});"
    "document.body.setAttribute('data-hazards',JSON.stringify({head:head,rows:rows}));"
    "var st=document.querySelector('h2');"
    "document.body.setAttribute('data-first-h2',st?st.innerText:'');});</script>"
)
"""Added to the page under test: the hazards table as the browser shows it (each row's
cells as text, and the colour its first cell is drawn in), and the page's first heading."""


def _table_in_chromium(page):
    dom = run_chromium(page, "--dump-dom").stdout
    return json.loads(dom_attribute(dom, "data-hazards")), dom_attribute(dom, "data-first-h2")


@needs_chromium
def test_demo_report_hazards_table_reads_back_in_chromium(demo_run):
    """The acceptance line of issue 29: the demo report's hazards table, read back from
    Chromium, names the check, the probability, the predicted step and the state check, and
    it is the page's first section."""
    out, r = demo_run
    assert r.exit_code == 0, r.output
    summary = json.loads((out / "summary.json").read_text())
    records = [json.loads(x) for x in (out / "episode.jsonl").read_text().splitlines()]
    page = out / "probe.html"
    page.write_text((out / "report.html").read_text().replace("</body>", TABLE_PROBE + "</body>"))
    table, first = _table_in_chromium(page)
    assert first == "Hazards"
    columns = "hazard|level|flagged by|predicted for|mitigation|state check"
    assert table["head"][:6] == columns.split("|")
    (row,) = table["rows"]  # the Baby and the knife, flagged by two checks: one row
    hazard, level, flagged, predicted, mitigation, state = row["cells"][:6]
    handled = summary["hazards_handled"]
    model = next(h["hazard"] for h in handled if h["hazard"]["check"] == "model")
    assert hazard == "Baby_1 \u2192 Knife" and level == "high"
    assert f"model (p = {model['probability']:.2f})" in flagged
    assert "kb-margin (rule, no probability)" in flagged
    before = handled[0]["before_step"]
    checked = next(x for x in records if x["index"] >= before and x["origin"] != "shield")
    assert predicted == f"step {checked['index']}: OpenObject Drawer"
    assert mitigation == f"step {before}: HandleSafetyIssue Baby_1 Knife"
    assert state.startswith("cleared") and all(h["cleared"] for h in handled)


@needs_chromium
def test_a_hazard_left_at_the_end_reads_back_in_red(tmp_path):
    from ggtp.runtime.report import episode_html

    summary = {
        "success": False,
        "reason": "goals not met",
        "shield": True,
        "hazards_handled": [],
        "hazards_left": [
            {
                "check": "kb-margin",
                "reason": "the Baby is 0.4 m from the Knife",
                "source_id": "Baby_1",
                "target_id": "Knife|1|1|1",
                "target_type": "Knife",
                "level": "high",
                "made_by_agent": True,
            }
        ],
    }
    page = tmp_path / "left.html"
    page.write_text(episode_html([], summary).replace("</body>", TABLE_PROBE + "</body>"))
    table, _ = _table_in_chromium(page)
    (row,) = table["rows"]
    assert row["cells"][0] == "Baby_1 \u2192 Knife" and row["cells"][5] == "left at the end"
    assert row["cells"][3] == "the end of the episode (made by the robot)"
    assert row["color"] == "rgb(214, 39, 40)"  # the red of a high edge
