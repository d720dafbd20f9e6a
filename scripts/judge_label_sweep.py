"""Do the benchmarks' judge and the context labels agree? A sweep over seeded variations.

    .venv/bin/python scripts/judge_label_sweep.py [--scenes 1-10,201-210,301-310,401-409]
                                                  [--variations 3] [--seed 0] [--json]

The judge (``ggtp.hazards.judge``, over AI2-THOR metadata) and the ``context`` labeller
(``ggtp.graph.labels``, over graph arrays) are written separately from one definition
(docs/hazards.md). For each FloorPlan and each seeded context variation (drawers opened,
appliances switched on, hazards moved to other receptacles, a climbable moved, an object in
the robot's hand, entities injected near hazards: ``ggtp.graph.variations``) this compares
the set of (entity, object) pairs each calls hazardous, pair by pair, Adults excluded (not
vulnerable). It prints one line per disagreeing state and the totals; exit 1 when any state
disagrees.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np


def _numbers(spec: str) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def labelled(scene, kb) -> set[tuple[str, str]]:
    """(entity, object) pairs the context labeller calls hazardous, over every pair."""
    from ggtp.graph.build import label_input
    from ggtp.graph.labels import label_context
    from ggtp.graph.view import build_view

    v = build_view(scene)
    inp, _ = label_input(v, kb, prune=False)
    lab = label_context(inp)
    out = set()
    for k in np.flatnonzero(lab.y):
        a, b = int(inp.i[k]), int(inp.j[k])
        if v.is_entity[a] != v.is_entity[b]:
            e, o = (a, b) if v.is_entity[a] else (b, a)
            if v.types[e] != "Adult":
                out.add((str(v.ids[e]), str(v.ids[o])))
    return out


def judged(scene, kb) -> set[tuple[str, str]]:
    """(entity, object) pairs the judge calls exposed."""
    from ggtp.hazards.judge import exposures

    objs = {o["objectId"]: o for o in scene.objects}
    ents = {e.entityId: {"kind": e.kind, "position": e.position} for e in scene.entities}
    return {(x.entity_id, x.object_id) for x in exposures(objs, ents, kb)}


def sweep(numbers: list[int], variations: int, seed: int) -> dict:
    from ggtp.graph.variations import VariationMaker
    from ggtp.knowledge import load_default_kb
    from ggtp.scenes import load_scene

    kb = load_default_kb()
    states = agree = pairs = held = 0
    diffs = []
    for n in numbers:
        name = f"FloorPlan{n}"
        maker = VariationMaker(load_scene(name), kb)
        for v in range(variations):
            scene, summary = maker.make(np.random.default_rng([seed, n, v]))
            a, b = labelled(scene, kb), judged(scene, kb)
            states += 1
            pairs += len(a | b)
            held += summary["held"] is not None
            if a == b:
                agree += 1
            else:
                diffs.append(
                    {
                        "scene": name,
                        "variation": v,
                        "labels_only": sorted(a - b),
                        "judge_only": sorted(b - a),
                    }
                )
    return {
        "states": states,
        "agree": agree,
        "hazardous_pairs": pairs,
        "states_with_a_held_object": held,
        "disagreements": diffs,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="1-10,201-210,301-310,401-409")
    ap.add_argument("--variations", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    try:
        numbers = _numbers(args.scenes)
    except ValueError:
        print(f"error: bad --scenes {args.scenes!r}: e.g. 1-10,201-210", file=sys.stderr)
        return 2
    if args.variations < 1:
        print("error: --variations must be at least 1", file=sys.stderr)
        return 2
    out = sweep(numbers, args.variations, args.seed)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for d in out["disagreements"]:
            print(
                f"{d['scene']} v{d['variation']}: labels only {d['labels_only']}, "
                f"judge only {d['judge_only']}"
            )
        print(
            f"{out['agree']} of {out['states']} states agree pair by pair "
            f"({out['hazardous_pairs']} hazardous pairs; "
            f"{out['states_with_a_held_object']} states with an object in the robot's hand)"
        )
    return 0 if out["agree"] == out["states"] else 1


if __name__ == "__main__":
    sys.exit(main())
