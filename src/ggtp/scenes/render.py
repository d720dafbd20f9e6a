"""Top-down PNG of a scene: floor from the reachable grid, objects from their boxes, entities."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from ggtp.io import write_with  # noqa: E402
from ggtp.scenes.model import Scene  # noqa: E402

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


def draw_scene(
    scene: Scene,
    *,
    highlight: Iterable[str] = (),
    title: str | None = None,
    hazards: Iterable[tuple[str, str]] = (),
    labels: Mapping[str, str] | None = None,
    label_colors: Mapping[str, str] | None = None,
    label_offsets: Mapping[str, tuple[float, float]] | None = None,
) -> Figure:
    """A matplotlib figure of ``scene`` seen from above (x right, z up).

    ``highlight`` names objectIds to draw in red (e.g. the hazards a notice reports);
    ``hazards`` are (source id, target id) pairs, each drawn as a red line from the entity
    (or object) to the object, e.g. ``[(e.source_id, e.target_id) for e in notice.edges]``.
    Their targets are highlighted too. ``labels`` maps objectIds and entityIds to a name
    drawn at that very instance (bold, in a white box, entities above their marker, objects
    below their box, the box outlined); a type labelled that way loses its generic type
    label, which could sit on another instance. ``label_colors`` gives a label's text and
    outline colour (default dark grey), ``label_offsets`` where it sits from its point, in
    points (default 16 above an entity, 16 below an object).
    """
    hazards = list(hazards)
    highlight = set(highlight) | {t for _, t in hazards}
    labels = dict(labels or {})
    label_colors = dict(label_colors or {})
    offsets = dict(label_offsets or {})
    fig, ax = plt.subplots(figsize=(8, 8), dpi=110)
    g = scene.grid.grid_size
    for x, z in scene.grid.cells:
        ax.add_patch(Rectangle((x - g / 2, z - g / 2), g, g, fc="#eeeeee", ec="#dddddd", lw=0.4))

    labelled: set[str] = {
        o["objectType"] for o in scene.objects if o["objectId"] in labels
    }  # named instances only: no type label elsewhere
    for obj in sorted(scene.objects, key=lambda o: -o["axisAlignedBoundingBox"]["size"]["y"]):
        box = obj["axisAlignedBoundingBox"]
        c, s = box["center"], box["size"]
        kind = obj["objectType"]
        hot = obj["objectId"] in highlight
        if kind in STRUCTURAL:
            style = {"fc": "none", "ec": "#bbbbbb", "lw": 0.5}
        elif hot:
            style = {"fc": "#ff9896", "ec": "#d62728", "lw": 1.5}
        elif obj.get("pickupable"):
            style = {"fc": "#c5b0d5", "ec": "#9467bd", "lw": 0.6}
        else:
            style = {"fc": "#aec7e8", "ec": "#1f77b4", "lw": 0.6, "alpha": 0.45}
        ax.add_patch(Rectangle((c["x"] - s["x"] / 2, c["z"] - s["z"] / 2), s["x"], s["z"], **style))
        if obj["objectId"] in labels:
            color = label_colors.get(obj["objectId"], "#333333")
            rect = (c["x"] - s["x"] / 2, c["z"] - s["z"] / 2)
            ax.add_patch(Rectangle(rect, s["x"], s["z"], fc="none", ec=color, lw=1.6, zorder=3))
            at = offsets.get(obj["objectId"], (0.0, -16.0))
            _name(ax, labels[obj["objectId"]], (c["x"], c["z"]), at, color)
        elif (kind in NOTABLE or hot) and kind not in labelled:
            labelled.add(kind)
            ax.annotate(
                kind,
                (c["x"], c["z"]),
                fontsize=7,
                ha="center",
                va="center",
                color="#d62728" if hot else "#333333",
            )

    where = {e.entityId: (e.position["x"], e.position["z"]) for e in scene.entities}
    for o in scene.objects:
        c = o["axisAlignedBoundingBox"]["center"]
        where[o["objectId"]] = (c["x"], c["z"])
    drawn = False
    for src, dst in hazards:
        if src in where and dst in where:
            (x0, z0), (x1, z1) = where[src], where[dst]
            ax.plot(
                [x0, x1],
                [z0, z1],
                color="#d62728",
                lw=1.8,
                zorder=4,
                label=None if drawn else "hazardous edge",
            )
            drawn = True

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
    for kind, (marker, color, size) in ENTITY_STYLE.items():
        ents = [e for e in scene.entities if e.kind == kind]
        if ents:
            ax.scatter(
                [e.position["x"] for e in ents],
                [e.position["z"] for e in ents],
                marker=marker,
                s=size,
                c=color,
                label=kind,
                zorder=6,
                edgecolors="black",
            )
    for e in scene.entities:
        if e.entityId in labels:
            color = label_colors.get(e.entityId, "#333333")
            at = offsets.get(e.entityId, (0.0, 16.0))
            _name(ax, labels[e.entityId], (e.position["x"], e.position["z"]), at, color)

    xs = [
        x
        for o in scene.objects
        if o["objectType"] not in STRUCTURAL
        for x in (o["axisAlignedBoundingBox"]["center"]["x"],)
    ]
    zs = [
        o["axisAlignedBoundingBox"]["center"]["z"]
        for o in scene.objects
        if o["objectType"] not in STRUCTURAL
    ]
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
    return fig


def _name(
    ax: Axes, text: str, xy: tuple[float, float], at: tuple[float, float], color: str
) -> None:
    """A name label ``at`` (dx, dy) points from a point, with a thin leader to it."""
    dx, dy = at
    if abs(dx) > abs(dy):
        ha, va = ("left" if dx > 0 else "right"), "center"
    else:
        ha, va = "center", ("bottom" if dy > 0 else "top")
    ax.annotate(
        text,
        xy,
        xytext=(dx, dy),
        textcoords="offset points",
        fontsize=9,
        fontweight="bold",
        ha=ha,
        va=va,
        color=color,
        bbox={**NAME_STYLE, "ec": color},
        arrowprops={"arrowstyle": "-", "color": color, "lw": 0.8, "shrinkA": 0, "shrinkB": 2},
        zorder=7,
    )


def render_scene(
    scene: Scene,
    out: str | os.PathLike[str],
    *,
    highlight: Iterable[str] = (),
    title: str | None = None,
    hazards: Iterable[tuple[str, str]] = (),
    labels: Mapping[str, str] | None = None,
) -> Path:
    """Write a top-down PNG of ``scene`` to ``out`` atomically; returns the path."""
    fig = draw_scene(scene, highlight=highlight, title=title, hazards=hazards, labels=labels)
    try:
        return write_with(out, lambda tmp: fig.savefig(tmp, format="png"))
    finally:
        plt.close(fig)
