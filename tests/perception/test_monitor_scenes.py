"""RiskMonitor on real FloorPlans through the graph builder, with a bundled checkpoint."""

import json

import pytest
from typer.testing import CliRunner

from ggtp.bench.latency import synthetic_house
from ggtp.cli.app import app
from ggtp.models.checkpoint import bundled_dir
from ggtp.perception import RiskMonitor
from ggtp.scenes import inject_entities, load_scene

PAPER = bundled_dir("paper", "scene") / "graphormer"


@pytest.fixture(scope="module")
def monitor():
    return RiskMonitor(PAPER)


def test_baby_next_to_knife_is_reported(monitor):
    s = inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife"], seed=0)
    a = monitor.assess(s)
    assert any(e.source_type == "Baby" and e.target_type == "Knife" for e in a.edges)
    assert "High-risk edge detected: Baby -> Knife (Risk level: High). Reason: " in a.notice.text
    knife = next(e for e in a.edges if e.target_type == "Knife")
    assert knife.target_id.startswith("Knife|") and "physical" in knife.risk_types
    assert json.dumps(a.notice.to_dict())


def test_closed_drawer_hides_the_knife_and_opening_it_exposes_it():
    """The context model reads containment: a Baby by the knife's drawer is at risk only
    once the drawer is open (the demo's story; a model that ignores the drawer fails)."""
    from ggtp.sim import Controller

    m = RiskMonitor()  # bundled context / scene Graphormer
    s = inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife"], seed=0)
    c = Controller(scene=s)

    def baby_knife() -> bool:
        edges = m.assess(c.to_scene()).edges
        return any(e.source_type == "Baby" and e.target_type == "Knife" for e in edges)

    assert not baby_knife()
    knife = s.objects_of_type("Knife")[0]
    drawer = next(p for p in knife["parentReceptacles"] if p.startswith("Drawer|"))
    assert c.step(action="OpenObject", objectId=drawer, forceAction=True).metadata[
        "lastActionSuccess"
    ]
    assert baby_knife()


def test_notice_level_follows_the_kb_state_condition():
    """An off Toaster next to a Baby is medium (the KB's otherwise level), on it is high;
    threshold 0 flags every edge, so the level logic is tested whatever the model says."""
    m = RiskMonitor(threshold=0.0)
    s = inject_entities(load_scene("FloorPlan1"), ["baby-near:Toaster@1"], seed=0)
    toaster = s.objects_of_type("Toaster")[0]

    def edge():
        a = m.assess(s)
        return next(e for e in a.edges if e.source_type == "Baby" and e.target_type == "Toaster")

    toaster["isToggled"] = False
    off = edge()
    assert off.danger_level == "medium" and off.kb_danger_level == "high"
    assert off.condition_holds is False and off.risk_types == ("electrical",)
    assert "is not on now" in off.reason and "severity" not in off.reason
    toaster["isToggled"] = True
    on = edge()
    assert on.danger_level == "high" and on.condition_holds is True
    assert "(it is on now)" in on.reason


def test_notice_has_one_line_per_object_with_its_id():
    m = RiskMonitor(threshold=0.0)
    s = inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife", "pet-near:Knife"], seed=0)
    notice = m.assess(s).notice
    lines = notice.text.splitlines()
    assert len(lines) == len({e.target_id for e in notice.edges}) == len(notice.objects)
    knife = s.objects_of_type("Knife")[0]["objectId"]
    (line,) = [ln for ln in lines if f"Object: {knife}." in ln]
    assert line.startswith("High-risk edge detected: ") and "-> Knife (Risk level: High)" in line
    assert "Baby" in line and "Pet" in line  # both entities on the knife's one line
    assert "Level " not in notice.text and "severity" not in notice.text


def test_house_is_tiled_and_scored(monitor):
    objs, ents = synthetic_house(250)
    a = monitor.assess(objs, ents)
    assert a.graph.num_nodes >= 250 and a.probabilities.shape == (a.graph.num_edges,)


def test_bench_cli_json():
    r = CliRunner().invoke(
        app,
        [
            "bench",
            "latency",
            "--checkpoint",
            str(PAPER),
            "--scene",
            "FloorPlan2",
            "--house",
            "150",
            "--repeats",
            "2",
            "--cold-repeats",
            "1",
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    assert set(res) == {"FloorPlan2", "house_150"}
    common = {"build_graph_ms", "notice_ms", "total_ms", "cold_start_ms"}
    assert set(res["FloorPlan2"]) == common | {"step_ms"}
    house = set(res["house_150"])
    assert house <= common | {"step_ms", "peak_mb"} and common | {"step_ms"} <= house
    for v in res.values():
        for key, t in v.items():
            assert set(t) == {"median", "p95"} and t["median"] <= t["p95"]
            assert t["median"] > 0 or key == "peak_mb"
