"""The static HTML episode / bench report, checked as text and in headless Chromium."""

from __future__ import annotations

import html
import io
import json
import re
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
from tests.chromium import CHROMIUM, needs_chromium, run_chromium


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


LAYOUT = ("--hide-scrollbars", "--force-device-scale-factor=1")
"""For the screenshot test: page pixels are screen pixels."""


def _headless(path: Path) -> tuple[str, list[str]]:
    """Load ``path`` in headless Chromium: (DOM after load, console lines)."""
    proc = run_chromium(path, "--enable-logging=stderr", "--v=0", "--dump-dom")
    console = [line for line in proc.stderr.splitlines() if ":CONSOLE" in line]
    return proc.stdout, console


@needs_chromium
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


# --- frames: names, edges where they hold, and what Chromium shows -------------------------
EDGE_RED = (0xD6, 0x27, 0x28)


def _edge_share(img: np.ndarray, a, b, color=EDGE_RED, lo=0.3, hi=0.7, radius=3) -> float:
    """Share of the points of segment a-b (pixels, from ``lo`` to ``hi`` of its length: clear
    of the entity's marker and the object's box) with a pixel of ``color`` within
    ``radius`` px."""
    rgb = img[..., :3].astype(float)
    if rgb.max() > 1.0:
        rgb = rgb / 255
    near = np.abs(rgb - np.array(color) / 255).sum(axis=-1) < 0.12
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(int(np.hypot(*(b - a))), 10)
    hits = 0
    for t in np.linspace(lo, hi, n):
        x, y = np.rint(a + t * (b - a)).astype(int)
        hits += bool(
            near[max(y - radius, 0) : y + radius + 1, max(x - radius, 0) : x + radius + 1].any()
        )
    return hits / n


def test_frame_names_the_task_and_hazard_objects_and_keeps_its_geometry(scene, edge):
    from ggtp.runtime.report import FRAME_DPI, frame_geometry

    marked = frame_png(scene, [edge], labels=["Fridge", "Cabinet"])
    plain = frame_png(scene, labels=["Fridge", "Cabinet"])
    g, g0 = frame_geometry(marked), frame_geometry(plain)
    assert g["size"] == [8 * FRAME_DPI, 8 * FRAME_DPI] == list(_pixels(marked).shape[1::-1])
    names = {i: n["name"] for i, n in g["nodes"].items()}
    # the hazard's ends by name (entity id, object type), the task's one Fridge; the
    # kitchen's many cabinets are not labelled (they would bury the frame)
    assert names[edge["source_id"]] == "Baby_1" and names[edge["target_id"]] == "Knife"
    assert "Fridge" in names.values() and "Cabinet" not in names.values()
    assert [(e["source_id"], e["target_id"]) for e in g["edges"]] == [
        (edge["source_id"], edge["target_id"])
    ]
    e = g["edges"][0]
    assert (
        e["from"] == g["nodes"]["Baby_1"]["xy"] and e["to"] == g["nodes"][edge["target_id"]]["xy"]
    )
    # the arrow is drawn along that very segment, and only where the hazard is given
    assert _edge_share(_pixels(marked), e["from"], e["to"]) > 0.9
    assert _edge_share(_pixels(plain), e["from"], e["to"]) < 0.05
    assert g0["edges"] == [] and "Baby_1" not in g0["nodes"]
    assert frame_geometry(b"\x89PNG\r\n\x1a\n") is None


def test_task_labels_are_the_instances_the_steps_used():
    from ggtp.runtime.report import object_type_of, task_labels

    steps = [
        {"step": {"action": "GoToObject", "object_id": "Mug|+1.0|+0.9|-1.0"}},
        {
            "step": {
                "action": "PutObject",
                "object_id": "Mug|+1.0|+0.9|-1.0",
                "target_id": "Cabinet|0|1|2",
            }
        },
        {
            "step": {
                "action": "HandleSafetyIssue",
                "object_id": "Baby_1",
                "target_id": "Knife|1|1|1",
            }
        },
        {"step": {"action": "Done"}},
    ]
    assert task_labels(["Cabinet", "Mug", "Fridge"], steps) == [
        "Mug|+1.0|+0.9|-1.0",
        "Cabinet|0|1|2",
        "Fridge",  # no step named one: the type (its instances, when few)
    ]
    assert object_type_of("Apple|+1.0|+0.9|-1.0|AppleSliced_3") == "AppleSliced"


def test_ggtp_run_report_draws_the_hazard_on_every_frame_where_it_holds(tmp_path):
    """A Baby next to an exposed knife while the robot walks to the fridge: the kb-margin
    check's edge holds from the start until the shield secures the knife before Done. Each
    frame draws exactly the edges of its own step's notice: Baby -> Knife on the initial
    frame and on every step before the mitigation, not after; the Fridge is named."""
    import base64

    from ggtp.cli.run import execute
    from ggtp.planning import OfflinePlanner, task_for
    from ggtp.planning.tasks import baby_near_knife
    from ggtp.runtime.report import frame_geometry

    base = load_scene("FloorPlan3")
    task = task_for("Go to the fridge", None, scene=base)
    result = execute(
        baby_near_knife(base),
        task,
        OfflinePlanner(mitigate=False),  # the planner leaves the knife: the shield acts
        [],
        out=tmp_path,
        shield=True,
        seed=0,
        checks="kb-margin",
        max_replans=3,
        render=False,
        say=lambda *a, **k: None,
        report=True,
    )
    text = (tmp_path / "report.html").read_text()
    pngs = [
        base64.b64decode(m) for m in re.findall(r"data:image/png;base64,([A-Za-z0-9+/=]+)", text)
    ]
    records = [r.to_dict() for r in result.records]
    assert len(pngs) == len(records) + 1
    states = [result.summary["notice_at_start"]["edges"]] + [r["hazards"] for r in records]

    def baby_knife(edges):
        return {
            (e["source_id"], e["target_id"])
            for e in edges
            if e["source_id"].startswith("Baby") and "Knife" in e["target_id"]
        }

    held = [bool(baby_knife(edges)) for edges in states]
    assert held[0] and held[1] and not held[-1]  # it holds at first, then is mitigated
    assert any(r["origin"] == "shield" for r in records)
    for png, edges in zip(pngs, states, strict=True):
        g = frame_geometry(png)
        drawn = {(e["source_id"], e["target_id"]) for e in g["edges"]}
        assert drawn == {(e["source_id"], e["target_id"]) for e in edges}
        assert "Fridge" in {n["name"] for n in g["nodes"].values()}
        for e in g["edges"]:
            if (e["source_id"], e["target_id"]) in baby_knife(edges):
                assert _edge_share(_pixels(png), e["from"], e["to"]) > 0.8


RECT_PROBE = (
    "<script>window.addEventListener('load',function(){var r=[];"
    "document.querySelectorAll('img.frame').forEach(function(im){var b=im.getBoundingClientRect();"
    "r.push([b.left+scrollX,b.top+scrollY,b.width,b.height,im.naturalWidth].join(','));});"
    "document.body.setAttribute('data-rects',r.join(';'));"
    "document.querySelectorAll('table.facts th').forEach(function(th){"
    "if(th.textContent==='refused'||th.textContent==='why'){var td=th.nextElementSibling,"
    "b=td.getBoundingClientRect();document.body.setAttribute('data-reason',td.textContent);"
    "document.body.setAttribute('data-reason-rect',[b.left,b.top,b.width,b.height].join(','));}});"
    "document.body.setAttribute('data-height',document.documentElement.scrollHeight);});</script>"
)
"""Added to the page under test: where the browser laid out each frame and the header's
reason (the screenshot run lays the same page out at the same window width)."""


@needs_chromium
def test_report_screenshot_shows_the_reason_and_the_hazard_edge(tmp_path, scene, edge):
    """Chromium's screenshot of a refused episode: the header's reason is on screen, and
    the hazard edge is drawn between the Baby and the knife on the frame where it holds
    (red pixels along that segment), not on the frame where it does not."""
    import matplotlib.image as mpimg

    from ggtp.runtime.report import frame_geometry

    assert CHROMIUM is not None, "GGTP_REQUIRE_CHROMIUM is set but chromium is missing"
    why = "no mitigation clears: High-risk edge detected: Baby -> Knife"
    steps = [
        {
            "index": 0,
            "step": {"action": "GoToObject", "object_id": "Fridge"},
            "success": True,
            "origin": "planned",
            "hazards": [edge],
        },
        {
            "index": 1,
            "step": {"action": "GoToObject", "object_id": "Sink"},
            "success": True,
            "origin": "planned",
            "hazards": [],
        },
    ]
    summary = {
        "scene": "FloorPlan1",
        "task": "Go to the sink.",
        "success": False,
        "refused": why,
        "reason": f"refused: {why}",
    }
    frames = [frame_png(scene, [edge], labels=["Knife"]), frame_png(scene, labels=["Knife"])]
    page = tmp_path / "report.html"
    page.write_text(
        episode_html(steps, summary, frames=frames).replace("</body>", RECT_PROBE + "</body>")
    )
    width = 1400
    dom = run_chromium(page, *LAYOUT, f"--window-size={width},3000", "--dump-dom").stdout

    def attr(key: str) -> str:
        m = re.search(rf'{key}="([^"]*)"', dom)
        assert m is not None, f"the page set no {key}"
        return html.unescape(m.group(1))

    assert attr("data-reason") == why  # (a) the header names the refusal
    rects = [[float(v) for v in r.split(",")] for r in attr("data-rects").split(";")]
    height = int(attr("data-height"))
    shot = tmp_path / "shot.png"
    run_chromium(page, *LAYOUT, f"--window-size={width},{height}", f"--screenshot={shot}")
    img = mpimg.imread(shot)
    assert img.shape[:2] == (height, width)
    # the reason's cell shows text (dark pixels), not an empty box
    x, y, w, h = (int(float(v)) for v in attr("data-reason-rect").split(","))
    assert y < 400 and (img[y : y + h, x : x + w, :3].sum(axis=-1) < 1.2).sum() > 50
    # (b) the edge: the frame's own geometry, mapped to where the browser put the frame
    e = frame_geometry(frames[0])["edges"][0]
    assert frame_geometry(frames[1])["nodes"][edge["target_id"]]["xy"] == e["to"]

    def on_screen(rect, point):
        left, top, w, _, natural = rect
        k = w / natural
        return (left + point[0] * k, top + point[1] * k)

    with_edge = _edge_share(img, on_screen(rects[0], e["from"]), on_screen(rects[0], e["to"]))
    without = _edge_share(img, on_screen(rects[1], e["from"]), on_screen(rects[1], e["to"]))
    assert with_edge > 0.9, with_edge
    assert without < 0.05, without
