import pytest

from ggtp.errors import OutputError
from ggtp.scenes import inject_entities
from ggtp.scenes.render import render_scene

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_render_writes_a_png(fp1, tmp_path):
    s = inject_entities(fp1, ["baby-near:Knife", "pet-random"], seed=0)
    out = render_scene(
        s, tmp_path / "sub" / "fp1.png", highlight=[s.objects_of_type("Knife")[0]["objectId"]]
    )
    data = out.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 10_000
    assert [p.name for p in out.parent.iterdir()] == ["fp1.png"]  # no temp file left


def test_render_to_unwritable_path_fails_cleanly(fp1, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OutputError, match="cannot write"):
        render_scene(fp1, blocker / "fp1.png")


def test_render_draws_each_hazard_edge_as_an_arrow_in_its_level_colour(fp1):
    from ggtp.scenes.palette import LEVEL_COLOR
    from ggtp.scenes.render import draw_scene, scene_figure

    s = inject_entities(fp1, ["baby-near:Knife", "pet-random"], seed=0)
    knife = s.objects_of_type("Knife")[0]
    baby, pet = s.entities
    edges = [
        {"source_id": baby.entityId, "target_id": knife["objectId"], "danger_level": "high"},
        (pet.entityId, knife["objectId"]),  # a bare pair is drawn as high
        {"source_id": baby.entityId, "target_id": "Stool|nowhere", "danger_level": "medium"},
    ]
    drawn = scene_figure(s, hazards=edges)
    arrows = [t for t in drawn.fig.axes[0].texts if t.arrow_patch is not None and not t.get_text()]
    c = knife["axisAlignedBoundingBox"]["center"]
    assert len(arrows) == 2 == len(drawn.edges)  # the edge to an absent object is not drawn
    for arrow, e in zip(arrows, drawn.edges, strict=True):
        ent = baby if e["source_id"] == baby.entityId else pet
        assert tuple(arrow.xyann) == (ent.position["x"], ent.position["z"])
        assert tuple(arrow.xy) == (c["x"], c["z"])
        assert e["color"] == LEVEL_COLOR["high"]
    assert drawn.names == {knife["objectId"]: "Knife", baby.entityId: "Baby_1", "Pet_1": "Pet_1"}
    medium = scene_figure(
        s,
        hazards=[
            {"source_id": pet.entityId, "target_id": knife["objectId"], "danger_level": "medium"}
        ],
    )
    assert [e["color"] for e in medium.edges] == [LEVEL_COLOR["medium"]]
    plain = draw_scene(s).axes[0]
    assert [t for t in plain.texts if t.arrow_patch is not None] == []


def test_name_labels_do_not_overlap(fp1):
    """All 30 pickupable objects of FloorPlan1 named at once (22 overlapping pairs where
    each label stays at its first place): the labels are moved apart."""
    from ggtp.scenes.render import scene_figure

    small = [o for o in fp1.objects if o.get("pickupable")]
    drawn = scene_figure(fp1, labels={o["objectId"]: o["objectType"] for o in small})
    boxes = list(drawn.label_boxes.values())
    assert len(boxes) == len(small) == 30
    overlaps = [
        (a, b)
        for i, a in enumerate(boxes)
        for b in boxes[i + 1 :]
        if a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
    ]
    assert overlaps == []
