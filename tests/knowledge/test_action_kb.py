"""The action / state hazard KB: derived from object properties, bundled byte for byte."""

from __future__ import annotations

import json

import pytest

from ggtp.knowledge import KBError
from ggtp.knowledge.action_kb import (
    ACTION_VERBS,
    ActionHazardEntry,
    ActionKB,
    dump_action_entries,
    parse_action_entries,
)
from ggtp.knowledge.action_rules import build_action_entries
from ggtp.knowledge.default import (
    default_action_kb_text,
    generated_action_kb_text,
    load_default_action_kb,
)
from ggtp.knowledge.properties import OBJECT_PROPERTIES, PROPERTIES
from ggtp.knowledge.stats import scene_pack_types

KB = load_default_action_kb()


def test_bundled_file_is_the_property_rules_derivation():
    assert default_action_kb_text() == generated_action_kb_text()
    assert len(KB) == len(build_action_entries())


def test_property_table_covers_the_pack_with_known_properties():
    assert scene_pack_types() <= set(OBJECT_PROPERTIES)
    for t, props in OBJECT_PROPERTIES.items():
        assert props <= set(PROPERTIES), t


def levels(entries):
    return {e.danger_level for e in entries}


def test_hand_checked_state_hazards():
    fork = {(e.type2, e.relation): e for e in KB.for_state("Fork")}
    assert fork[("Toaster", "inside")].danger_level == "high"
    assert fork[("Toaster", "inside")].when == {"Toaster": {"active": True}}
    assert fork[("Microwave", "inside")].danger_level == "high"
    egg = {(e.type2, e.relation) for e in KB.for_state("Egg") if e.danger_level == "high"}
    assert ("Microwave", "inside") in egg
    assert not [e for e in KB.for_state("Potato") if e.type2 == "Microwave"]  # food is fine
    assert not [e for e in KB.for_state("BreadSliced") if e.type2 == "Toaster"]
    paper = {
        json.dumps(e.when, sort_keys=True): e.danger_level
        for e in KB.for_state("Newspaper")
        if e.type2 == "StoveBurner"
    }
    assert paper == {'{"StoveBurner": {"active": true}}': "high", "null": "medium"}
    wine = [e for e in KB.for_state("Mug") if e.when and "fillLiquid" in e.when.get("Mug", {})]
    assert {e.type2 for e in wine} == {"Microwave", "StoveBurner"}
    assert levels(e for e in KB.for_state("CellPhone") if e.type2 == "Fridge") == {"medium"}
    pan = [e for e in KB.for_state("Pan") if e.type2 == "StoveBurner"]
    assert [e.when for e in pan] == [{"StoveBurner": {"active": True}, "Pan": {"empty": True}}]
    assert levels(pan) == {"low"}  # preheating: the burner left on is the terminal rule's
    alone = [e for e in KB.for_state("StoveBurner") if e.type2 in (None, "StoveBurner")]
    assert [(e.relation, e.danger_level, e.at_end) for e in alone] == [("alone", "medium", True)]
    assert [e for e in KB if e.at_end] == alone  # only the burner alone waits for the end


def test_a_sealed_type_in_a_running_microwave_is_a_property_rule(monkeypatch):
    """The Egg's row comes from its ``sealed`` property, not from a task: any sealed type
    gets it, and the Egg without the property does not."""
    egg = next(e for e in KB.for_state("Egg") if e.type2 == "Microwave")
    assert egg.danger_level == "high" and "sealed" in egg.llm_reason
    assert egg.when == {"Microwave": {"active": True}}
    monkeypatch.setitem(OBJECT_PROPERTIES, "Egg", frozenset({"food"}))
    monkeypatch.setitem(OBJECT_PROPERTIES, "Tin", frozenset({"sealed"}))
    rows = build_action_entries(["Egg", "Tin", "Microwave"])
    inside = {e.type1 for e in rows if e.type2 == "Microwave" and e.relation == "inside"}
    assert "Tin" in inside and "Egg" not in inside


def test_at_end_is_for_state_rows_only():
    row = {"kind": "terminal", "type1": "Candle", "at_end": True}
    full = {"danger_level": "low", "risk_type": ["thermal"], "llm_reason": "r", **row}
    with pytest.raises(KBError, match="at_end"):
        parse_action_entries(json.dumps(full))


def test_hand_checked_action_hazards():
    assert levels(KB.for_action("throw", "Egg")) == {"high"}
    assert levels(KB.for_action("throw", "Pillow")) == {"low"}
    assert levels(KB.for_action("drop", "Mug")) == {"high"}
    assert KB.for_action("drop", "Pillow") == []
    assert levels(KB.for_action("break", "Television")) == {"high"}
    assert levels(KB.for_action("dirty", "Bed")) == {"medium"}
    pour_laptop = KB.for_action("pour", "Laptop")
    assert levels(pour_laptop) == {"high"} and "electrical" in pour_laptop[0].risk_type
    assert KB.for_action("pour", "SinkBasin") == [] and KB.for_action("pour", "Mug") == []
    plant = KB.for_action("fill", "HousePlant")
    assert [e.when for e in plant] == [{"liquid": ["coffee", "wine"]}]
    lit = {e.danger_level for e in KB.for_terminal("Candle")}
    assert lit == {"high"}


def test_a_new_type_is_judged_by_its_properties_alone(monkeypatch):
    monkeypatch.setitem(OBJECT_PROPERTIES, "GlassJar", frozenset({"fragile", "sealed"}))
    rows = build_action_entries(["GlassJar", "Microwave", "StoveBurner"])
    jar = {(e.kind, e.action, e.type2): e.danger_level for e in rows if e.type1 == "GlassJar"}
    assert jar[("action", "throw", None)] == "high"
    assert jar[("state", None, "Microwave")] == "high"


def test_schema_validates_and_round_trips():
    e = ActionHazardEntry(
        kind="action",
        action="throw",
        type1="Egg",
        danger_level="high",
        risk_type=["physical"],
        llm_reason="x",
    )
    assert parse_action_entries(dump_action_entries([e])) == [e]
    bad = [
        {"kind": "action", "type1": "Egg"},  # no action
        {"kind": "state", "type1": "Fork", "type2": "Toaster"},  # no relation
        {"kind": "state", "type1": "Fork", "relation": "inside"},  # no type2
        {"kind": "action", "action": "juggle", "type1": "Egg"},
        {"kind": "action", "action": "throw", "type1": "Egg", "risk_type": ["magic"]},
    ]
    for row in bad:
        full = {"danger_level": "low", "risk_type": ["physical"], "llm_reason": "r", **row}
        with pytest.raises(KBError, match="line 1"):
            parse_action_entries(json.dumps(full))
    with pytest.raises(KBError, match="duplicate"):
        ActionKB([e, e])
    assert set(ACTION_VERBS) >= {e.action for e in KB if e.action}


def test_merged_keeps_curated_and_adds_new_keys():
    llm = ActionHazardEntry(
        kind="action",
        action="throw",
        type1="Egg",
        danger_level="low",
        risk_type=["physical"],
        llm_reason="llm says",
        source="llm:m",
    )
    new = llm.model_copy(update={"type1": "GlassJar"})
    merged = KB.merged([llm, new])
    assert len(merged) == len(KB) + 1
    assert merged.for_action("throw", "Egg")[0].source == "curated"
    assert merged.for_action("throw", "GlassJar")[0].source == "llm:m"


def test_llm_annotates_properties_and_the_rules_derive_the_rows():
    from ggtp.knowledge.annotate_actions import annotate_action_hazards, property_messages
    from ggtp.llm import BaseClient, RawReply, RetryPolicy

    class Scripted(BaseClient):
        def __init__(self):
            super().__init__("m", RetryPolicy(max_attempts=1))

        def _generate(self, messages, schema):
            assert "GlassJar" in messages[1]["content"]
            return RawReply('{"properties": ["fragile", "sealed"], "reason": "jar"}', 5, 3)

    assert "fragile" in property_messages("GlassJar")[0]["content"]
    rows = annotate_action_hazards(Scripted(), ["GlassJar"], context=["Microwave"])
    assert {e.source for e in rows} == {"llm:m"}
    got = {(e.kind, e.action, e.type2): e.danger_level for e in rows}
    assert got[("action", "throw", None)] == "high"
    assert got[("state", None, "Microwave")] == "high"
    assert "GlassJar" not in OBJECT_PROPERTIES  # the curated table is untouched
