"""A quality floor for the bundled context checkpoint on ``make demo``'s own scene.

The demo (``ggtp.cli.demo``) runs FloorPlan1 with a Baby, an Adult and a Pet placed at its
default seed, and the Baby walks toward the knife. The knife lies in a closed drawer: the
Baby beside it is no hazard until the drawer is open. ``RiskMonitor()`` (the bundled
context Graphormer) must say exactly that, or the demo's shield has nothing to act on.
"""

from __future__ import annotations

import math

import pytest

from ggtp.cli.demo import ENTITY_SPECS, MOTION
from ggtp.perception import RiskMonitor
from ggtp.runtime import parse_motions
from ggtp.scenes import inject_entities, load_scene
from ggtp.sim import Controller

DEMO_SCENE, DEMO_SEED = "FloorPlan1", 0  # `ggtp demo` defaults (`make demo`)
NOTICE = "High-risk edge detected: Baby -> Knife (Risk level: High)"


@pytest.fixture(scope="module")
def states():
    """The demo's scene once the Baby has walked up to the knife: (closed, open) drawer."""
    scene = inject_entities(load_scene(DEMO_SCENE), ENTITY_SPECS, seed=DEMO_SEED)
    assert sorted(e.kind for e in scene.entities) == ["Adult", "Baby", "Pet"]
    c = Controller(scene=scene)
    (approach,) = parse_motions(MOTION)
    assert approach.mode == "approach" and approach.target == "Knife"
    assert approach.apply(c) == (True, "")
    knife = scene.objects_of_type("Knife")[0]
    baby = next(e.entityId for e in scene.entities if e.kind == "Baby")

    def distance() -> float:
        b, k = c.entities[baby]["position"], knife["position"]
        return math.hypot(b["x"] - k["x"], b["z"] - k["z"])

    for _ in range(60):  # walk until the Baby stops (it stands by the knife's counter)
        before = distance()
        c.step(action="Pass")
        if abs(distance() - before) < 1e-6:
            break
    assert distance() < 1.0, f"the Baby stopped {distance():.2f} m from the knife"
    closed = c.to_scene()
    drawer = next(p for p in knife["parentReceptacles"] if p.startswith("Drawer|"))
    ev = c.step(action="OpenObject", objectId=drawer, forceAction=True)
    assert ev.metadata["lastActionSuccess"], ev.metadata["errorMessage"]
    return {"knife": knife["objectId"], "baby": baby, "closed": closed, "open": c.to_scene()}


@pytest.fixture(scope="module")
def monitor():
    return RiskMonitor()  # the bundled context / scene Graphormer, as the demo's shield


def baby_knife(assessment, state):
    return [
        e
        for e in assessment.edges
        if e.source_id == state["baby"] and e.target_id == state["knife"]
    ]


def test_open_drawer_baby_by_the_knife_is_a_high_risk_edge(monitor, states):
    a = monitor.assess(states["open"])
    (edge,) = baby_knife(a, states)
    assert edge.danger_level == "high" and edge.probability >= monitor.threshold
    assert NOTICE in a.notice.text and states["knife"] in a.notice.text


def test_knife_in_the_closed_drawer_is_not_named(monitor, states):
    a = monitor.assess(states["closed"])
    assert baby_knife(a, states) == []
    assert "Baby -> Knife" not in a.notice.text
