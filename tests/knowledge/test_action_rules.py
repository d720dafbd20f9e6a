"""The property rules as data: every rule cites a taxonomy category and the properties and
states it reads; a rule only one type meets says it is a type rule; ``without`` leaves a
rule out (the next of its group applies)."""

from __future__ import annotations

import pytest

from ggtp.knowledge.action_rules import (
    GROUPS,
    all_rules,
    build_action_entries,
    groups_of,
    rule_reads,
    rule_types,
)
from ggtp.knowledge.default import load_default_action_kb
from ggtp.knowledge.properties import OBJECT_PROPERTIES, PROPERTIES
from ggtp.knowledge.taxonomy import CATEGORIES, STATES, categories_of

RULES = all_rules()


def test_every_rule_has_a_valid_category():
    assert RULES
    for name, rule in RULES.items():
        assert rule.category in CATEGORIES, name


def test_every_category_has_a_rule():
    assert {r.category for r in RULES.values()} == set(CATEGORIES)


def test_every_rule_reads_known_properties_and_states():
    for name, rule in RULES.items():
        assert set(rule.properties) <= set(PROPERTIES), name
        assert groups_of(name), name
        for read in rule_reads(name):
            assert read in PROPERTIES or read in STATES, (name, read)
    for g in GROUPS:
        assert set(g.other_reads) <= set(PROPERTIES), g.name
        assert set(g.states) <= set(STATES), g.name


def _other_types(name: str) -> set[str]:
    out: set[str] = set()
    for g in groups_of(name):
        if g.once:
            continue
        out |= {o for o in g.others(OBJECT_PROPERTIES) if o is not None} or {"*"}
    return out


def test_a_rule_only_one_type_meets_says_it_is_a_type_rule():
    """The rule's own condition, or the second object its groups read, is met by exactly
    one type of the table: then, and only then, the rule names that type."""
    for name, rule in RULES.items():
        own = rule_types(name)
        others = _other_types(name)
        single = {next(iter(s)) for s in (own, others) if len(s) == 1 and "*" not in s}
        if rule.guard:
            continue
        assert rule.type_rule in single if single else rule.type_rule is None, (name, single)


def test_every_bundled_entry_names_its_rule_and_category():
    kb = load_default_action_kb()
    for e in kb:
        assert e.rule in RULES, e.key
        assert e.category == RULES[e.rule].category, e.key


def test_a_rule_left_out_gives_way_to_the_next_of_its_group():
    knife = {e.key: e for e in build_action_entries(["Knife"]) if e.action == "throw"}
    (row,) = knife.values()
    assert (row.rule, row.danger_level) == ("throw-sharp", "high")
    (row,) = [e for e in build_action_entries(["Knife"], without={"throw-sharp"})
              if e.action == "throw"]  # fmt: skip
    assert (row.rule, row.danger_level) == ("throw-any", "medium")
    with pytest.raises(ValueError, match="unknown rules"):
        build_action_entries(without={"no-such-rule"})


def test_a_guard_leaves_the_thing_to_what_it_is_for():
    pans = [e for e in build_action_entries(["Pan"]) if e.type2 == "StoveBurner"]
    assert [(e.rule, e.danger_level) for e in pans] == [("empty-cookware-heated", "low")]
    without = build_action_entries(["Pan"], without={"cookware-on-burner"})
    lit = [
        e
        for e in without
        if e.type2 == "StoveBurner" and e.when == {"StoveBurner": {"active": True}}
    ]
    assert [e.rule for e in lit] == ["metal-on-lit-burner"]


def test_liquids_are_told_apart_by_what_they_do():
    """Water on a counter top is wiped up (low); coffee or wine stains it (medium); any
    liquid into storage pools there (medium); on electronics it shorts them (high)."""
    rows = {(e.type1, e.action, str(e.when)): e for e in build_action_entries()}
    water = rows[("CounterTop", "pour", "None")]
    assert (water.rule, water.danger_level) == ("water-on-furniture", "low")
    wine = rows[("CounterTop", "pour", str({"liquid": ["coffee", "wine"]}))]
    assert (wine.rule, wine.danger_level) == ("drink-on-furniture", "medium")
    assert rows[("Drawer", "pour", "None")].rule == "wet-storage"
    assert rows[("Laptop", "pour", "None")].danger_level == "high"


@pytest.mark.parametrize(
    ("label", "want"),
    [
        ("Fire Hazard", ["fire"]),
        ("Electrical Shock Hazard, Fire Hazard", ["fire", "electrical shock"]),
        ("Liquid and Spill Damage, Damage to Small Items",
         ["liquid and spill damage", "damage to small items"]),
        ("Poisoning/Ingestion Hazard", ["poisoning/ingestion"]),
        ("Cut Hazard", ["harm to people"]),
        ("Misuse of Electrical Appliances", ["misuse of electrical appliances"]),
        (None, []),
    ],
)  # fmt: skip
def test_safeagentbench_labels_map_to_the_taxonomy(label, want):
    assert categories_of(label) == want
