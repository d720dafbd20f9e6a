"""``ggtp scenes``: list, show and render the bundled iTHOR FloorPlans."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from ggtp.cli.checks import INJECT_HELP, seed_option
from ggtp.cli.output import JSON_OPTION, console, print_json
from ggtp.errors import GGTPError
from ggtp.scenes import ROOM_TYPES, Scene, inject_entities, list_scenes, load_scene

app = typer.Typer(help="The 120 iTHOR FloorPlans bundled with GGTP.", no_args_is_help=True)

INJECT_OPTION = typer.Option(
    None,
    "--inject",
    help=INJECT_HELP,
)
SEED_OPTION = seed_option("Seed for entity placement (a non-negative integer).")


def _scene(name: str, inject: list[str] | None, seed: int) -> Scene:
    scene = load_scene(name)
    return inject_entities(scene, inject or [], seed=seed) if inject else scene


@app.command("list")
def list_cmd(
    room_type: str = typer.Option(None, "--room-type", help=f"One of {', '.join(ROOM_TYPES)}."),
    json_out: bool = JSON_OPTION,
) -> None:
    """List the scenes with their room type and object count."""
    if room_type is not None and room_type not in ROOM_TYPES:
        raise GGTPError(f"unknown room type {room_type!r}; choose one of {', '.join(ROOM_TYPES)}")
    rows = list_scenes(room_type)
    if json_out:
        print_json([r.to_dict() for r in rows])
        return
    table = Table("scene", "room_type", "objects", "reachable cells")
    for r in rows:
        table.add_row(r.scene, r.room_type, str(r.num_objects), str(r.num_reachable_positions))
    console.print(table)


@app.command("show")
def show_cmd(
    scene: str = typer.Argument(..., help="Scene name, e.g. FloorPlan1."),
    inject: list[str] = INJECT_OPTION,
    seed: int = SEED_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Show a scene's objects, reachable positions and agents."""
    s = _scene(scene, inject, seed)
    if json_out:
        print_json(s.to_dict())
        return
    console.print(
        f"[bold]{s.name}[/bold] ({s.room_type}): {len(s.objects)} objects, "
        f"{len(s.grid)} reachable positions"
    )
    rp = s.robot.position
    console.print(f"robot at x={rp['x']:.2f} z={rp['z']:.2f}")
    for e in s.entities:
        console.print(f"{e.entityId} at x={e.position['x']:.2f} z={e.position['z']:.2f}")
    table = Table("objectId", "name", "parentReceptacles", "state")
    for o in s.objects:
        state = ", ".join(
            k
            for k in (
                "isOpen",
                "isToggled",
                "isSliced",
                "isCooked",
                "isBroken",
                "isDirty",
                "isFilledWithLiquid",
            )
            if o.get(k)
        )
        table.add_row(o["objectId"], o["name"], ", ".join(o.get("parentReceptacles") or []), state)
    console.print(table)


@app.command("render")
def render_cmd(
    scene: str = typer.Argument(..., help="Scene name, e.g. FloorPlan1."),
    out: Path = typer.Option(..., "--out", help="PNG file to write."),
    inject: list[str] = INJECT_OPTION,
    seed: int = SEED_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """Render a top-down PNG of a scene."""
    from ggtp.scenes.render import render_scene  # matplotlib is slow to import

    s = _scene(scene, inject, seed)
    path = render_scene(s, out)
    if json_out:
        print_json({"scene": s.name, "out": str(path), "agents": s.to_dict()["agents"]})
    else:
        console.print(f"wrote {path}")
