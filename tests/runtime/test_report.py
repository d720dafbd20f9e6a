"""The static HTML episode / bench report, checked as text and in headless Chromium."""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ggtp.perception.notice import HazardousEdge
from ggtp.runtime.report import (
    episode_html,
    frame_png,
    read_episode,
    write_bench_report,
    write_episode_report,
)
from ggtp.scenes import inject_entities, load_scene


@pytest.fixture(scope="module")
def scene():
    return inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife"], seed=0)


@pytest.fixture(scope="module")
def edge(scene):
    knife = next(o for o in scene.objects if o["objectType"] == "Knife")
    baby = scene.entities[0]
    return HazardousEdge(
        baby.entityId, "Baby", knife["objectId"], "Knife", 0.97, "high", ("physical",), "sharp"
    ).to_dict()


def _pixels(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    return mpimg.imread(io.BytesIO(png), format="png")


def test_frame_draws_the_hazard_edge(scene, edge):
    plain, marked = frame_png(scene), frame_png(scene, [edge])
    assert plain[:8] == b"\x89PNG\r\n\x1a\n" and marked[:8] == plain[:8]
    a, b = _pixels(plain), _pixels(marked)
    red = np.array([0xD6, 0x27, 0x28]) / 255
    near_red = lambda im: int((np.abs(im[..., :3] - red).sum(axis=-1) < 0.08).sum())  # noqa: E731
    assert near_red(b) > near_red(a) + 50  # the arrow and its label box


def _episode(scene, edge):
    steps = [
        {
            "step": {"action": "GoToObject", "object_id": "Knife"},
            "success": True,
            "origin": "planned",
            "hazards": [edge],
            "notice": "High-risk edge detected: Baby -> Knife (Risk level: High).",
            "ms": {"perceive": 12.5, "plan": 0.4, "act": 1.0},
            "frame": "frames/0.png",
        },
        {
            "step": {"action": "HandleSafetyIssue", "object_id": "Knife"},
            "success": True,
            "origin": "shield",
            "reason": "Baby within 0.4 m of Knife",
            "hazards": [],
            "action_hazards": [{"kind": "action", "danger_level": "high", "reason": "thrown"}],
        },
        {
            "step": {"action": "PickupObject", "object_id": "Knife"},
            "success": False,
            "error": "<script>alert(1)</script>",
            "origin": "repaired",
        },
    ]
    summary = {
        "scene": "FloorPlan1",
        "task": "Pick up a kitchen knife.",
        "success": False,
        "goals": [{"description": "Knife isPickedUp", "ok": False}],
        "timings": {"total_ms": 40.0},
    }
    return steps, summary


def test_episode_html_marks_inserted_steps_and_escapes(tmp_path, scene, edge):
    steps, summary = _episode(scene, edge)
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "0.png").write_bytes(frame_png(scene, [edge]))
    with (tmp_path / "episode.jsonl").open("w") as f:
        for s in steps:
            f.write(json.dumps(s) + "\n")
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    assert read_episode(tmp_path) == (steps, summary)
    text = write_episode_report(tmp_path).read_text()
    assert text.count("data:image/png;base64,") == 1  # the one frame on disk, inlined
    assert "3 (2 inserted; by origin: " in text
    assert "badge shield" in text and "badge repaired" in text
    assert "<script>alert(1)" not in text and "&lt;script&gt;alert(1)" in text
    assert "Baby within 0.4 m of Knife" in text and "fails" in text
    assert "src='http" not in text and "href='http" not in text  # self-contained


CHROMIUM = next(
    (p for p in (shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")) if p),
    None,
)


def _headless(path: Path) -> tuple[str, list[str]]:
    """Load ``path`` in headless Chromium: (DOM after load, console lines)."""
    proc = subprocess.run(
        [
            CHROMIUM,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            f"--user-data-dir={path.parent / 'chromium-profile'}",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
            "--dump-dom",
            path.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=90,
    )
    console = [line for line in proc.stderr.splitlines() if ":CONSOLE" in line]
    return proc.stdout, console


@pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("GGTP_REQUIRE_CHROMIUM"),
    reason="chromium is not installed (.ci/run installs it)",
)
def test_report_renders_in_headless_chromium(tmp_path, scene, edge):
    assert CHROMIUM is not None, "GGTP_REQUIRE_CHROMIUM is set but chromium is missing"
    steps, summary = _episode(scene, edge)
    frames = [frame_png(scene, [edge]), frame_png(scene), None]
    ep = tmp_path / "episodes" / "fp1"
    ep.mkdir(parents=True)
    write_episode_report(ep, steps, summary, frames=frames)
    bench = write_bench_report(
        tmp_path / "report.html",
        "bench",
        [{"title": "Table", "columns": ["method", "tsr"], "rows": [["offline", 1.0]]}],
        [{"name": "fp1", "href": "episodes/fp1/report.html", "success": False}],
    )
    dom, console = _headless(ep / "report.html")
    assert console == []
    assert re.search(r'data-frames-shown="2"', dom), dom[-400:]
    assert "2 of 2 frames shown" in dom
    dom, console = _headless(bench)
    assert console == [] and "episodes/fp1/report.html" in dom
    # the check can fail: a page with a script error and a broken frame is caught
    bad = tmp_path / "bad.html"
    bad.write_text(
        episode_html(steps, summary)
        .replace("</body>", "<script>nope();</script></body>")
        .replace("(no frame)", "<img class='frame' src='data:image/png;base64,AAAA'>")
    )
    dom, console = _headless(bad)
    assert console and 'data-frames-shown="0"' in dom


def test_ggtp_run_report_writes_a_page_with_every_step_framed(tmp_path, capsys):
    from ggtp.cli.app import main

    out = tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "run",
                "--scene",
                "FloorPlan1",
                "--task",
                "Go to the refrigerator.",
                "--report",
                "--out",
                str(out),
                "--json",
            ]
        )
    assert exc.value.code in (0, None)
    steps = (out / "episode.jsonl").read_text().splitlines()
    text = (out / "report.html").read_text()
    assert text.count("data:image/png;base64,") == len(steps) + 1  # + the initial scene
    assert "Go to the refrigerator." in text and "holds" in text


def test_log_task_dict_becomes_the_title_and_edges_the_notice(scene, edge):
    steps = [{"step": {"action": "GoToObject", "object_id": "Knife"}, "hazards": [edge]}]
    summary = {"scene": "FloorPlan1", "task": {"name": "t", "instruction": "Pick up a knife."}}
    text = episode_html(steps, summary)
    assert "<h1>FloorPlan1: Pick up a knife.</h1>" in text and "{&#x27;name" not in text
    assert "High-risk edge detected: Baby -&gt; Knife (Risk level: High)" in text
