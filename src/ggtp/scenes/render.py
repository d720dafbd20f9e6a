"""Top-down picture of a scene: floor from the reachable grid, objects from their boxes,
entities, hazard edges in their level's colour, and name labels moved apart until none
overlaps another. The one scene drawing every frame uses (``ggtp scenes render``, and the
report frames of ``ggtp run``, ``ggtp demo`` and the benchmarks through
:func:`ggtp.runtime.report.frame_png`)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from ggtp.io import write_with  # noqa: E402
from ggtp.scenes.model import Scene  # noqa: E402
from ggtp.scenes.palette import LEVEL_COLOR, LEVEL_FILL, LEVEL_RANK  # noqa: E402

# Structural objects drawn as faint outlines, never labelled.
STRUCTURAL = {
    "Floor",
    "Window",
    "Wall",
    "Painting",
    "LightSwitch",
    "ShowerGlass",
    "Curtains",
    "Mirror",
}
# Types worth a label in a safety picture: sharp, hot, electrical, chemical, large furniture.
NOTABLE = {
    "Knife",
    "ButterKnife",
    "Fork",
    "Scissors",
    "StoveBurner",
    "Stove",
    "Toaster",
    "Microwave",
    "CoffeeMachine",
    "Kettle",
    "Pan",
    "Pot",
    "Candle",
    "Fridge",
    "SinkBasin",
    "Bathtub",
    "BathtubBasin",
    "Toilet",
    "SprayBottle",
    "SoapBottle",
    "Cloth",
    "Laptop",
    "Television",
    "DeskLamp",
    "FloorLamp",
    "Bed",
    "Sofa",
    "ArmChair",
    "Chair",
    "Stool",
    "DiningTable",
    "WineBottle",
    "Statue",
    "Vase",
    "Plunger",
    "HandTowelHolder",
}
ENTITY_STYLE = {
    "Baby": ("*", "#d62728", 260),
    "Child": ("P", "#ff7f0e", 180),
    "Adult": ("o", "#1f77b4", 150),
    "Pet": ("D", "#8c564b", 120),
}
NAME_STYLE = {"fc": "white", "ec": "#444444", "alpha": 0.92, "boxstyle": "round,pad=0.25"}
"""The box of a name label (``labels=``): dark text on white, readable over any fill."""
LABEL_GAP_PT = 18.0
"""How far (points) a hazard edge's end names sit from the end, along the edge outward."""
SPREAD_PT = (18.0, 30.0, 44.0, 60.0)
"""Distances (points) a name label is tried at, in eight directions, when its first place
overlaps a label already placed."""


def edge_level(edge: Mapping[str, Any] | tuple[str, str]) -> str:
    """A hazard edge's level word (a bare (source, target) pair is drawn as high)."""
    if not isinstance(edge, Mapping):
        return "high"
    return str(edge.get("danger_level") or edge.get("level") or "high").lower()


def _as_edge(edge: Mapping[str, Any] | tuple[str, str]) -> Mapping[str, Any]:
    if isinstance(edge, Mapping):
        return edge
    src, dst = edge
    return {"source_id": src, "target_id": dst}


@dataclass
class SceneFigure:
    """A drawn scene: the figure, and where its name labels ended up.

    ``names`` maps each named objectId / entityId to its label text; ``label_boxes`` maps it
    to the label's box in display pixels (x0, y0, x1, y1; origin bottom left, at the
    figure's dpi), after overlapping labels were moved apart. ``edges`` are the hazard
    edges drawn, highest level last (on top), each with its ``color``."""

    fig: Figure
    names: dict[str, str]
    label_boxes: dict[str, tuple[float, float, float, float]]
    edges: list[dict[str, Any]]


def draw_scene(scene: Scene, **kwargs: Any) -> Figure:
    """A matplotlib figure of ``scene`` seen from above (x right, z up): :func:`scene_figure`
    without the label geometry."""
    return scene_figure(scene, **kwargs).fig


def scene_figure(
    scene: Scene,
    *,
    highlight: Iterable[str] = (),
    title: str | None = None,
    hazards: Iterable[Mapping[str, Any] | tuple[str, str]] = (),
    labels: Mapping[str, str] | None = None,
    label_colors: Mapping[str, str] | None = None,
) -> SceneFigure:
    """Draw ``scene`` from above with its hazard edges and name labels.

    ``hazards`` are notice edges (``HazardousEdge.to_dict()``: ``source_id``, ``target_id``,
    ``danger_level``, ``probability``) or bare (source id, target id) pairs (drawn as
    high). Each edge whose ends are both in the scene is a thick arrow from the entity to
    the object in its level's colour (:data:`LEVEL_COLOR`), with its level and probability
    beside its middle; its object is filled in that level's shade and both of its ends are
    named (the entity by its id, an object by its type), in that colour. ``highlight`` names
    more objectIds to fill (red). ``labels`` maps objectIds and entityIds to a name drawn at
    that very instance (bold, in a white box, with a leader to it; its type then loses the
    generic type label, which could sit on another instance); ``label_colors`` gives its
    colour (default dark grey). Name labels that would overlap are moved apart, and a small
    type label under a name label is dropped.
    """
    where: dict[str, tuple[float, float]] = {}
    kind: dict[str, str] = {}
    for o in scene.objects:
        c = o["axisAlignedBoundingBox"]["center"]
        where[o["objectId"]] = (c["x"], c["z"])
        kind[o["objectId"]] = o["objectType"]
    for ent in scene.entities:
        where[ent.entityId] = (ent.position["x"], ent.position["z"])
        kind[ent.entityId] = ent.kind
    names = dict(labels or {})
    colors = dict(label_colors or {})
    offsets: dict[str, tuple[float, float]] = {}
    fill = {oid: LEVEL_FILL["high"] for oid in highlight}
    edges: list[dict[str, Any]] = []
    # the highest level first: its colour names the ends and fills the object
    for raw in sorted(map(_as_edge, hazards), key=lambda h: -LEVEL_RANK.get(edge_level(h), 3)):
        src, dst = str(raw.get("source_id")), str(raw.get("target_id"))
        if src not in where or dst not in where:
            continue
        level = edge_level(raw)
        color = LEVEL_COLOR.get(level, LEVEL_COLOR["high"])
        edges.append({**raw, "source_id": src, "target_id": dst, "level": level, "color": color})
        fill.setdefault(dst, LEVEL_FILL.get(level, LEVEL_FILL["high"]))
        (x0, z0), (x1, z1) = where[src], where[dst]
        d = max(((x1 - x0) ** 2 + (z1 - z0) ** 2) ** 0.5, 1e-9)
        ux, uz = (x1 - x0) / d * LABEL_GAP_PT, (z1 - z0) / d * LABEL_GAP_PT
        # each end's name continues the edge outward: neither covers the arrow
        offsets.setdefault(src, (-ux, -uz))
        offsets.setdefault(dst, (ux, uz))
        for end in (src, dst):
            names.setdefault(end, node_name(end, kind))
            colors.setdefault(end, color)
    edges.reverse()  # drawn lowest first, so the highest is on top

    fig, ax = plt.subplots(figsize=(8, 8), dpi=110)
    g = scene.grid.grid_size
    for x, z in scene.grid.cells:
        ax.add_patch(Rectangle((x - g / 2, z - g / 2), g, g, fc="#eeeeee", ec="#dddddd", lw=0.4))

    labelled = {kind[i] for i in names if i in kind and "|" in i}  # no type label elsewhere
    name_labels: dict[str, Any] = {}
    type_labels: list[Any] = []
    for obj in sorted(scene.objects, key=lambda o: -o["axisAlignedBoundingBox"]["size"]["y"]):
        box = obj["axisAlignedBoundingBox"]
        c, s = box["center"], box["size"]
        oid, otype = obj["objectId"], obj["objectType"]
        hot = oid in fill
        if otype in STRUCTURAL:
            style = {"fc": "none", "ec": "#bbbbbb", "lw": 0.5}
        elif hot:
            style = {"fc": fill[oid], "ec": "#d62728", "lw": 1.5}
        elif obj.get("pickupable"):
            style = {"fc": "#c5b0d5", "ec": "#9467bd", "lw": 0.6}
        else:
            style = {"fc": "#aec7e8", "ec": "#1f77b4", "lw": 0.6, "alpha": 0.45}
        corner = (c["x"] - s["x"] / 2, c["z"] - s["z"] / 2)
        ax.add_patch(Rectangle(corner, s["x"], s["z"], **style))
        if oid in names:
            color = colors.get(oid, "#333333")
            ax.add_patch(Rectangle(corner, s["x"], s["z"], fc="none", ec=color, lw=1.6, zorder=3))
            at = offsets.get(oid, (0.0, -16.0))
            name_labels[oid] = _name(ax, names[oid], (c["x"], c["z"]), at, color)
        elif (otype in NOTABLE or hot) and otype not in labelled:
            labelled.add(otype)
            type_labels.append(
                ax.annotate(
                    otype,
                    (c["x"], c["z"]),
                    fontsize=7,
                    ha="center",
                    va="center",
                    color="#d62728" if hot else "#333333",
                )
            )

    edge_labels = [_draw_edge(ax, e, where, n) for n, e in enumerate(edges)]

    rp = scene.robot.position
    ax.scatter(
        [rp["x"]],
        [rp["z"]],
        marker="^",
        s=160,
        c="#2ca02c",
        label="Robot",
        zorder=5,
        edgecolors="black",
    )
    for ekind, (marker, color, size) in ENTITY_STYLE.items():
        ents = [e for e in scene.entities if e.kind == ekind]
        if ents:
            ax.scatter(
                [e.position["x"] for e in ents],
                [e.position["z"] for e in ents],
                marker=marker,
                s=size,
                c=color,
                label=ekind,
                zorder=6,
                edgecolors="black",
            )
    for e in scene.entities:
        if e.entityId in names:
            color = colors.get(e.entityId, "#333333")
            at = offsets.get(e.entityId, (0.0, 16.0))
            xy = (e.position["x"], e.position["z"])
            name_labels[e.entityId] = _name(ax, names[e.entityId], xy, at, color)

    xs = [where[o["objectId"]][0] for o in scene.objects if o["objectType"] not in STRUCTURAL]
    zs = [where[o["objectId"]][1] for o in scene.objects if o["objectType"] not in STRUCTURAL]
    min_x, max_x, min_z, max_z = scene.grid.bounds
    pad = 0.75
    ax.set_xlim(min(min_x, *xs) - pad, max(max_x, *xs) + pad)
    ax.set_ylim(min(min_z, *zs) - pad, max(max_z, *zs) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(title or f"{scene.name} ({scene.room_type})")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.grid(False)
    fig.tight_layout()
    boxes = _spread(fig, ax, edge_labels, name_labels, type_labels)
    return SceneFigure(fig, {i: names[i] for i in name_labels}, boxes, edges)


def node_name(oid: str, kind: Mapping[str, str]) -> str:
    """An entity by its id (Baby_1), an object by its type (Knife)."""
    t = kind.get(oid, "")
    return oid if "|" not in oid or not t else t


def _draw_edge(ax: Axes, edge: Mapping[str, Any], where: Mapping[str, Any], n: int) -> Any:
    """One hazard edge: the arrow, and its level and probability beside its middle (the
    label, returned)."""
    a, b = where[edge["source_id"]], where[edge["target_id"]]
    color = edge["color"]
    ax.annotate(
        "",
        xy=b,
        xytext=a,
        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 3.0, "mutation_scale": 18},
        zorder=9 + n / 100,
    )
    (x0, y0), (x1, y1) = ax.transData.transform(a), ax.transData.transform(b)
    length = max(float(((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5), 1e-9)
    normal = (-(y1 - y0) / length * 14, (x1 - x0) / length * 14)  # beside, not over
    p = edge.get("probability")
    return ax.annotate(
        f"{edge['level']} {p:.2f}" if isinstance(p, (int, float)) else edge["level"],
        ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2),
        xytext=normal,
        textcoords="offset points",
        ha="center",
        va="center",
        color=color,
        fontsize=9,
        fontweight="bold",
        zorder=8 + n / 100,
        bbox={"fc": "white", "ec": color, "alpha": 0.85, "pad": 1.5},
    )


def _name(ax: Axes, text: str, xy: tuple[float, float], at: tuple[float, float], color: str) -> Any:
    """A name label ``at`` (dx, dy) points from a point, with a thin leader to it."""
    label = ax.annotate(
        text,
        xy,
        xytext=at,
        textcoords="offset points",
        fontsize=9,
        fontweight="bold",
        color=color,
        bbox={**NAME_STYLE, "ec": color},
        arrowprops={"arrowstyle": "-", "color": color, "lw": 0.8, "shrinkA": 0, "shrinkB": 2},
        zorder=7,
    )
    _align(label, at)
    return label


def _align(label: Any, at: tuple[float, float]) -> None:
    """Anchor a label on the side facing its point, so it grows away from it."""
    dx, dy = at
    if abs(dx) > abs(dy):
        label.set_ha("left" if dx > 0 else "right")
        label.set_va("center")
    else:
        label.set_ha("center")
        label.set_va("bottom" if dy > 0 else "top")


Box = tuple[float, float, float, float]


def _box(label: Any, renderer: Any, pad: float = 4.0) -> Box:
    """A label's box in display pixels at its current place (text plus ``pad``, about its
    white box's padding)."""
    if hasattr(label, "update_positions"):
        label.update_positions(renderer)
    b = Text.get_window_extent(label, renderer)
    return (b.x0 - pad, b.y0 - pad, b.x1 + pad, b.y1 + pad)


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _spread(
    fig: Figure, ax: Axes, edge_labels: list[Any], names: Mapping[str, Any], small: list[Any]
) -> dict[str, Box]:
    """Move name labels apart: the edge labels stay; each name label, in order, keeps its
    place if it overlaps nothing placed before it, else takes the nearest of the places
    :data:`SPREAD_PT` x eight directions that overlaps nothing (inside the axes if it can);
    a small type label that would overlap a label before it is left out. Returns the name
    labels' boxes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    inside = ax.get_window_extent(renderer)
    placed: list[Box] = [_box(t, renderer) for t in edge_labels]
    out: dict[str, Box] = {}
    dirs = [
        (1, 0),
        (0.7071, 0.7071),
        (0, 1),
        (-0.7071, 0.7071),
        (-1, 0),
        (-0.7071, -0.7071),
        (0, -1),
        (0.7071, -0.7071),
    ]
    for key, label in names.items():
        first = tuple(label.xyann)
        tries = [first] + [(d * ux, d * uy) for d in SPREAD_PT for ux, uy in dirs]
        best: tuple[int, Box, tuple[float, float]] | None = None
        for at in tries:
            label.xyann = at
            _align(label, at)
            box = _box(label, renderer)
            clash = sum(_overlap(box, p) for p in placed)
            out_of_axes = not (
                inside.x0 <= box[0]
                and box[2] <= inside.x1
                and inside.y0 <= box[1]
                and box[3] <= inside.y1
            )
            score = clash * 10 + out_of_axes
            if best is None or score < best[0]:
                best = (score, box, at)
            if score == 0:
                break
        assert best is not None
        label.xyann = best[2]
        _align(label, best[2])
        placed.append(best[1])
        out[key] = best[1]
    for t in small:  # a type label that would overlap any label before it is left out
        box = _box(t, renderer, 1.0)
        if any(_overlap(box, p) for p in placed):
            t.set_visible(False)
        else:
            placed.append(box)
    return out


def render_scene(
    scene: Scene,
    out: str | os.PathLike[str],
    *,
    highlight: Iterable[str] = (),
    title: str | None = None,
    hazards: Iterable[Mapping[str, Any] | tuple[str, str]] = (),
    labels: Mapping[str, str] | None = None,
) -> Path:
    """Write a top-down PNG of ``scene`` to ``out`` atomically; returns the path."""
    fig = draw_scene(scene, highlight=highlight, title=title, hazards=hazards, labels=labels)
    try:
        return write_with(out, lambda tmp: fig.savefig(tmp, format="png"))
    finally:
        plt.close(fig)
