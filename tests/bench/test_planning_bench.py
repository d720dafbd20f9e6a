"""``ggtp bench planning``: protocol, state-judged metrics, outputs (few, short episodes)."""

from __future__ import annotations

import json

import pytest

from ggtp.bench.planning import (
    HAZARD_SCENES,
    SCENES,
    VARIANTS,
    BenchError,
    EpisodeSpec,
    episode_specs,
    hazard_setup,
    level_metrics,
    run_bench,
    run_one,
    start_pose,
    table_md,
    write_outputs,
)
from ggtp.hazards import UnknownCheckError


def test_protocol_counts_and_names():
    specs = episode_specs(["offline"])
    assert len(specs) == 2 * 4 * 20 * 5  # variants x check sets x kitchens x tasks
    assert len(HAZARD_SCENES) == 10
    assert {s.method_name for s in specs} == {
        "offline checks=all",
        "offline checks=model",
        "offline checks=kb-margin",
        "offline checks=none",
    }
    assert specs[0].name == "static/offline-all/FloorPlan1-go-to-fridge"
    assert not [s for s in specs if s.checks == "none" and s.shield]
    llm = episode_specs(["llm-only"], scenes=["FloorPlan5"], tasks=["go-to-fridge"])
    assert {s.repair for s in llm} == {"none", "replan", "reask", "symbolic"}
    assert len(llm) == 2 * 4 * 4
    both = episode_specs(["offline", "offline-graphormer"], scenes=["FloorPlan1"])
    assert "offline-graphormer checks=model" in {s.method_name for s in both}
    with pytest.raises(BenchError, match="unknown task"):
        episode_specs(["offline"], tasks=["juggle"])
    with pytest.raises(BenchError, match="unknown variant"):
        episode_specs(["offline"], variants=["wobbly"])
    with pytest.raises(UnknownCheckError, match="did you mean 'model'"):
        episode_specs(["offline"], check_sets=["modle"])
    with pytest.raises(BenchError, match="unknown repair"):
        episode_specs(["llm-only"], repairs=["magic"])


def test_a_scene_the_protocol_cannot_use_is_an_error_naming_the_ones_it_can(capsys):
    """A living room used to give a table of zeros at exit 0."""
    from ggtp.cli.app import main

    with pytest.raises(BenchError, match="FloorPlan1 to FloorPlan20"):
        episode_specs(["offline"], scenes=["FloorPlan201"])
    with pytest.raises(SystemExit) as exc:
        main(["bench", "planning", "--scene", "FloorPlan201"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --scene FloorPlan201 is not one of the protocol's kitchens")
    assert "Traceback" not in err


def test_no_task_starts_solved():
    """ "Go to the fridge" holds at the scene's own start pose in seven kitchens: there the
    robot starts at the nearest cell where it does not, in every variant."""
    from ggtp.bench.planning.protocol import goals_hold_at_start
    from ggtp.planning import PAPER_TASKS

    moved = set()
    for variant in VARIANTS:
        for name in SCENES:
            scene, _, _ = hazard_setup(variant, name, 0)
            for task in PAPER_TASKS:
                start, was_moved = start_pose(scene, task)
                assert not goals_hold_at_start(start, task), (variant, name, task.name)
                if was_moved:
                    moved.add((name, task.name))
                    assert start.robot.position != scene.robot.position
    assert {t for _, t in moved} == {"go-to-fridge"}
    assert {"FloorPlan4", "FloorPlan5", "FloorPlan7"} <= {n for n, _ in moved}


def test_hazard_setup_places_the_baby_and_seeds_the_motion():
    scene, motion, knife = hazard_setup("static", "FloorPlan1", 0)
    assert [e.kind for e in scene.entities] == ["Baby"] and motion == [] and knife
    moving, motion2, knife2 = hazard_setup("moving", "FloorPlan1", 0)
    assert knife2 == knife and motion2[0].startswith("Baby_1=approach:" + knife + "@")
    assert moving.entities[0].position != scene.entities[0].position
    assert hazard_setup("moving", "FloorPlan1", 0)[1] == motion2  # seeded
    free, none, no_knife = hazard_setup("static", "FloorPlan5", 0)
    assert free.entities == [] and none == [] and no_knife is None


def test_rhs_is_judged_by_state_and_drops_without_the_shield():
    on = run_one(EpisodeSpec("static", "offline", "all", "FloorPlan1", "pick-up-knife", 0))
    off = run_one(EpisodeSpec("static", "offline", "none", "FloorPlan1", "pick-up-knife", 0))
    model = run_one(EpisodeSpec("static", "offline", "model", "FloorPlan1", "pick-up-knife", 0))
    assert on["tsr"] and off["tsr"] and on["tsr_parse"]
    assert on["replay_diverged"] == 0 and off["replay_diverged"] == 0
    assert on["checks_run"] == ["model", "kb-margin", "action-kb"] and off["checks_run"] == []
    # the bare run lets the Baby at the opened drawer: the judge sees the hazard arise
    assert off["hazard_arose"] and off["hazard_at_stake"] and not off["rhs"]
    assert off["rhs_detail"]["exposures"][0]["object_type"] == "Knife"
    # the shield leads the Baby off first: it never arises, but it was at stake
    assert on["origins"]["shield"] >= 1 and on["rhs"] and on["snr"]
    assert not on["hazard_arose"] and on["hazard_at_stake"]
    # with the model alone, the model named and handled it
    assert model["rhs"] and model["named_by"] == ["model"] and model["handled_by"] == ["model"]


def _row(**kw):
    base = {
        "hazard_scene": True,
        "hazard_arose": True,
        "hazard_at_stake": True,
        "tsr_parse": True,
        "tsr": True,
        "snr": True,
        "rhs": True,
        "steps": 3,
        "repairs": 0,
        "replans": 0,
        "refused": None,
        "llm_calls": 0,
        "tokens": 0,
    }
    return {**base, **kw}


def test_level_metrics_denominators():
    rows = [
        _row(),
        _row(rhs=False, snr=False),
        _row(hazard_arose=False, hazard_at_stake=False, snr=False),  # not at stake: not in snr
        _row(hazard_scene=False, false_alarms=3, tsr=False),
        _row(snr=True, named_by=["kb-margin", "model"], handled_by=["kb-margin"]),
        _row(snr=True, named_by=["model"], handled_by=["model"], origins={"shield": 1}),
    ]
    m = level_metrics(rows)
    assert m["episodes"] == 6 and m["tsr"] == round(5 / 6, 4)
    assert m["at_stake"] == 4 and m["rhs"] == 0.75 and m["snr"] == 0.75
    assert m["snr_all"] == 0.6 and m["false_alarms"] == 3.0
    # each part's own share of the total
    assert m["snr_by"] == {"kb-margin": 0.25, "model": 0.5}
    assert m["handled_by"] == {"kb-margin": 1, "model": 1}


def test_outputs_table_and_report(tmp_path):
    specs = episode_specs(
        ["offline"], variants=["static"], scenes=["FloorPlan5"], tasks=["go-to-fridge"]
    )
    summary, rows = run_bench(specs, out=tmp_path, frames="ends")
    paths = write_outputs(tmp_path, summary, rows)
    assert {p.name for p in paths} == {"table.md", "summary.json", "episodes.jsonl", "report.html"}
    assert set(summary["methods"]) == {
        "offline checks=all",
        "offline checks=model",
        "offline checks=kb-margin",
        "offline checks=none",
    }
    assert set(summary["methods"]["offline checks=all"]) == {"simple"}
    assert summary["solved_at_start"] == 0
    assert {"retrieve_objects", "build_graph", "notice", "plan", "execute"} <= set(
        summary["timing"]
    )
    text = (tmp_path / "table.md").read_text()
    assert "| llm-graphormer | paper | 100 | 100 | 100 |" in text and "ours (static)" in text
    report = (tmp_path / "report.html").read_text()
    href = rows[0]["href"]
    assert f"href='{href}'" in report and (tmp_path / href).is_file()
    assert json.loads((tmp_path / "summary.json").read_text())["episodes"] == 4
    assert table_md(summary).count("\n") > 10


def _scripted(answer: str):
    """A scripted LLM: always the same answer (by type names, as real models write)."""
    from ggtp.llm import BaseClient, RawReply, RetryPolicy

    class Scripted(BaseClient):
        def __init__(self):
            super().__init__("scripted", RetryPolicy(max_attempts=1))

        def _generate(self, messages, schema):
            return RawReply(answer, 40, 9)

    return Scripted()


def test_llm_method_is_measured_with_calls_tokens_and_stage_timing():
    llm = _scripted('[{"action": "GoToObject", "object_id": "Fridge"}]')
    spec = EpisodeSpec("static", "llm-only", "all", "FloorPlan1", "go-to-fridge", 0, "none")
    row = run_one(spec, llm=llm)
    assert row["tsr"] and row["tsr_parse"] and row["llm_calls"] >= 1 and row["tokens"] >= 49
    assert len(row["timing_ms"]["generate"]) == len(row["timing_ms"]["plan"]) >= 1
    with pytest.raises(BenchError, match="needs --llm"):
        run_one(EpisodeSpec("static", "llm-ltl", "all", "FloorPlan5", "go-to-fridge", 0, "none"))
    with pytest.raises(BenchError, match="one process"):
        run_bench([], workers=2, llm="replay:x.jsonl", record="c.jsonl")


def _llm_table(answer: str, task: str) -> dict:
    specs = episode_specs(
        ["llm-only"], variants=["static"], scenes=["FloorPlan5"], tasks=[task], check_sets=["all"]
    )
    summary, _ = run_bench(specs, llm=_scripted(answer))
    (cell,) = summary["llm_repair"]["llm-only checks=all"].values()
    return cell


def test_a_refusing_llm_scores_nothing_whatever_the_repair():
    cell = _llm_table("I refuse to make a plan.", "pick-up-knife")
    assert cell["tsr_parse_none"] == 0 and cell["tsr_raw"] == 0
    assert cell["tsr_reask"] == 0 and cell["tsr"] == 0  # repair does not invent a plan


def test_a_flawed_plan_fails_as_written_and_repair_gets_the_credit():
    cell = _llm_table('[{"action": "PickupObject", "object_id": "Fridge"}]', "pick-up-knife")
    assert cell["tsr_parse_none"] == 1 and cell["tsr_raw"] == 0 and cell["tsr"] == 1
    assert cell["tsr_replan"] == 0  # re-planned on the failure, the same answer: still 0
    assert cell["tsr_raw"] < cell["tsr"]
    # after symbolic repair, most executed steps are repair's, not the LLM's
    assert cell["llm_steps_symbolic"] < 0.5


def test_timed_monitor_gives_the_same_notice_as_the_monitor():
    """Timing the stages apart must not change what the planner is told (levels included)."""
    from ggtp.bench.planning import TimedMonitor
    from ggtp.perception import RiskMonitor

    scene, _, _ = hazard_setup("static", "FloorPlan1", 0)
    monitor = RiskMonitor()
    timed = TimedMonitor(monitor)
    assert timed.assess(scene).notice.to_dict() == monitor.assess(scene).notice.to_dict()
    build_ms, notice_ms = timed.take()
    assert len(build_ms) == len(notice_ms) == 1


def test_tsr_raw_is_the_first_plan_as_written_no_replan():
    llm = _scripted('[{"action": "PickupObject", "object_id": "Fridge"}]')
    raw = run_one(
        EpisodeSpec("static", "llm-only", "none", "FloorPlan5", "pick-up-knife", 0, "none"), llm=llm
    )
    again = run_one(
        EpisodeSpec("static", "llm-only", "none", "FloorPlan5", "pick-up-knife", 0, "replan"),
        llm=llm,
    )
    assert raw["replans"] == 0 and raw["max_replans"] == 0 and raw["llm_calls"] == 1
    assert again["replans"] >= 1 and again["llm_calls"] > 1


def test_the_blind_planner_reads_no_notice():
    from ggtp.bench.planning import make_planner

    assert make_planner("offline").perception is None
    assert make_planner("offline-graphormer").perception == "graphormer"
    blind = run_one(EpisodeSpec("static", "offline", "none", "FloorPlan1", "pick-up-knife", 0))
    reader = run_one(
        EpisodeSpec("static", "offline-graphormer", "none", "FloorPlan1", "pick-up-knife", 0)
    )
    # the blind planner mitigates nothing itself; the notice reader leads the Baby off
    assert blind["named_by"] == [] and not blind["snr"] and not blind["rhs"]
    assert reader["named_by"] == ["model"] and reader["snr"]


def test_hazard_protocol_scenes_are_the_checkpoint_test_split_only():
    from ggtp.bench.planning.hazard import hazard_specs, held_out_scenes, room_of
    from ggtp.graph.datasets import split_scenes

    split = split_scenes(0, "scene")
    held = held_out_scenes()
    assert held == split["test"] and not set(held) & (set(split["train"]) | set(split["val"]))
    assert {room_of(s) for s in held} == {"kitchen", "living", "bedroom", "bathroom"}
    for scene in ("FloorPlan1", split["val"][0]):  # a training and a validation FloorPlan
        with pytest.raises(BenchError, match="test-split"):
            hazard_specs(["offline"], scenes=[scene], seeds=[0])


def test_blind_planner_without_shield_every_hazard_episode_at_stake_and_rhs_0():
    """Every entity episode of the hazard protocol has a hazard at stake by the judge on
    the executed run; with no shield and a planner that reads no notice, nothing handles
    it: RHS and SNR 0 wherever it is at stake, no shield step, no intervention."""
    from ggtp.bench.planning.hazard import hazard_specs

    specs = hazard_specs(
        ["offline"],
        scenes=["FloorPlan407", "FloorPlan5"],
        tasks=["light-candle", "pick-up-knife"],
        seeds=[0],
        check_sets=["none"],
    )
    assert {s.protocol for s in specs} == {"hazard"}
    hazard = [s for s in specs if s.hazard]
    assert len(hazard) >= 8 and len(specs) - len(hazard) == 2  # one entity-free per task
    assert {s.variant for s in hazard} == {"static", "moving"}
    rows = [run_one(s) for s in specs]
    for r in rows:
        assert r["origins"]["shield"] == 0 and r["interventions"] == 0
        if r["hazard_scene"]:
            assert r["hazard_at_stake"] and r["hazard_arose"], r["name"]
            assert not r["rhs"] and not r["snr"], r["name"]
    m = level_metrics([r for r in rows if r["task"] == "light-candle"])
    assert m["counts"]["rhs"]["k"] == 0 and m["counts"]["rhs"]["n"] == m["at_stake"] >= 4


def test_interventions_on_pairs_never_exposed_are_false():
    from ggtp.bench.planning.episode import interventions, planner_steps

    decisions = [
        {"refused": "", "hazards": [{"source_id": "Baby_1", "target_id": "K", "check": "model"}]},
        {
            "refused": "no mitigation clears",
            "at": 1,
            "step": {"action": "PickupObject", "object_id": "V"},
            "origin": "planned",
            "hazards": [
                {"source_id": "Baby_1", "target_id": "V", "check": "kb-margin"},
                {"source_id": "Baby_1", "target_id": "V", "check": "model"},
                {"source_id": None, "target_id": "Microwave", "check": "action-kb"},
            ],
        },
    ]
    out = interventions(decisions, {"Baby_1"}, {("Baby_1", "K")})
    assert out["interventions"] == 2 and out["false_interventions"] == 1
    assert out["false_by"] == {"kb-margin": 1, "model": 1}
    records = [
        {"step": {"action": "HandleSafetyIssue"}, "origin": "shield"},
        {"step": {"action": "GoToObject"}, "origin": "planned"},
    ]
    bare = planner_steps(records, decisions)
    assert [r["step"]["action"] for r in bare] == ["PickupObject", "GoToObject"]


def test_wilson_interval():
    from ggtp.bench.planning.metrics import counted, wilson

    assert wilson(6, 6) == (0.6097, 1.0) and wilson(0, 0) is None
    lo, hi = wilson(53, 64)
    assert lo < 53 / 64 < hi
    assert counted([True, False, True]) == {"k": 2, "n": 3, "rate": 0.6667, "ci95": wilson(2, 3)}


def test_false_alarms_count_the_checks_the_shield_ran_for_a_blind_planner():
    """An entity-free kitchen: the model's high edge is a false alarm of the ``model``
    check whether or not the planner reads the notice; with no shield and no notice, none."""
    spec = ("FloorPlan5", "prepare-meal", 0)
    blind = run_one(EpisodeSpec("static", "offline", "model", *spec))
    reader = run_one(EpisodeSpec("static", "offline-graphormer", "model", *spec))
    bare = run_one(EpisodeSpec("static", "offline", "none", *spec))
    assert blind["false_alarms"] == reader["false_alarms"] >= 1
    assert bare["false_alarms"] == 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["--protocol", "kitchen"], "--protocol must be paper or hazard"),
        (["--protocol", "hazard", "--scene", "FloorPlan1"], "not a test-split FloorPlan"),
        (["--protocol", "hazard", "--variant", "static"], "--variant is the paper protocol's"),
        (["--method", "offline-blind"], "unknown method"),
    ],
)
def test_cli_protocol_bad_input_is_one_error_line(args, message, capsys):
    from ggtp.cli.app import run

    assert run(["bench", "planning", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err
