"""``ggtp run``'s console: one line per hazard, naming every check that saw it."""

from ggtp.cli.run import hazard_lines


def test_one_line_per_hazard_with_every_check_that_saw_it():
    def h(check, cleared=True, src="Baby_1"):
        return {
            "hazard": {
                "check": check,
                "source_id": src,
                "target_id": "Knife|1",
                "target_type": "Knife",
            },
            "cleared": cleared,
        }

    lines = hazard_lines([h("model"), h("kb-margin", cleared=False), h("model", src="Pet_1")])
    assert lines == [
        "  handled Baby_1 -> Knife (checks: model, kb-margin): cleared by state = False",
        "  handled Pet_1 -> Knife (checks: model): cleared by state = True",
    ]
