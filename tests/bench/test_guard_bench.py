"""ggtp bench guard: its step sequence, its house scenes, what it reports, bad input."""

from __future__ import annotations

import json

import pytest

from ggtp.bench.guard import bench_guard, bench_scene, typical_steps
from ggtp.bench.latency import BenchInputError, house_scene, synthetic_house
from ggtp.cli.app import run
from ggtp.perception import IncrementalMonitor
from ggtp.sim import Controller


def test_typical_steps_are_seeded_varied_and_succeed():
    scene = bench_scene("FloorPlan1")
    plan = typical_steps(scene, 30, seed=3)
    assert plan == typical_steps(scene, 30, seed=3)
    assert plan != typical_steps(scene, 30, seed=4)
    actions = {s["action"] for s in plan}
    assert {"PickupObject", "OpenObject"} <= actions and actions & {"RotateLeft", "MoveAhead"}
    c = Controller(scene=scene)
    assert all(c.step(**s).success for s in plan)  # drawn from what works there


def test_house_scene_runs_in_the_controller_with_the_synthetic_house_objects():
    scene = house_scene(500, seed=1)
    objects, entities = synthetic_house(500, seed=1)
    assert scene.objects == objects
    assert [e.entityId for e in scene.entities] == [e.entityId for e in entities]
    c = Controller(scene=scene)
    for e in scene.entities:  # each entity stands on its own room's cell
        x, z = scene.grid.cells[e.cell]
        assert (x, z) == pytest.approx((e.position["x"], e.position["z"]), abs=0.2)
    assert c.step(action="RotateLeft").success


def test_bench_guard_reports_overhead_and_parts():
    r = bench_guard(
        scenes=("FloorPlan1",), houses=(), steps=4, repeats=1, monitor=IncrementalMonitor()
    )
    fp = r["FloorPlan1"]
    assert fp["steps"] == 4 and fp["nodes"] == 80  # 77 objects, a Baby, an Adult, a Pet
    for key in ("overhead_ms", "overhead_cpu_ms", "overhead_reading_ms", "guarded_ms"):
        assert fp[key]["p95"] >= fp[key]["median"]
    assert fp["guarded_ms"]["median"] > fp["unguarded_ms"]["median"]
    assert {"snapshot", "predict", "views", "perceive", "check model", "restore"} <= set(
        fp["parts"]
    )
    assert set(fp["parts"]) == set(fp["parts_cpu"])


def test_cli_json_and_bad_input(capsys):
    assert (
        run(["bench", "guard", "--scene", "FloorPlan1", "--steps", "2", "--repeats", "1", "--json"])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["FloorPlan1"] and out["FloorPlan1"]["steps"] == 2
    for args in (["--scene", "house_x"], ["--monitor", "nope"], ["--steps", "0"]):
        assert run(["bench", "guard", *args]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ")
    with pytest.raises(BenchInputError):
        bench_guard(scenes=(), houses=(0,))
