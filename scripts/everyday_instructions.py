"""How many of the 40 everyday instructions reach their goals (issue 29's acceptance).

Runs each case of ``tests/planning/data/everyday_instructions.json`` as the test does
(reader -> offline planner -> episode under the default shield, the bundled monitor; the
case's own goals judged on the executed state) and prints one line per case and the count
per room type and in all:

    PYTHONPATH=src .venv/bin/python scripts/everyday_instructions.py [--no-shield]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-shield", action="store_true", help="run the planner bare")
    args = ap.parse_args()

    import torch
    from tests.planning.test_everyday_instructions import CASES, ROOMS, outcome, room_of

    from ggtp.perception import RiskMonitor

    torch.set_num_threads(1)
    monitor = RiskMonitor()
    kinds: dict[str, list[str]] = {room: [] for room in ROOMS}
    start = time.perf_counter()
    for case in CASES:
        o = outcome(case, monitor, shield=not args.no_shield)
        kinds[room_of(case["scene"])].append(o.kind)
        why = f"  ({o.why[:150]})" if o.why else ""
        print(f"{o.kind:13s} {case['scene']:13s} {case['text']}{why}")
    print()
    total = [k for ks in kinds.values() for k in ks]
    for room, ks in kinds.items():
        print(f"{room:11s} reached {ks.count('reached')} / {len(ks)}")
    others = {k: total.count(k) for k in ("refused", "error", "failed", "wrong-success")}
    print(
        f"{'all':11s} reached {total.count('reached')} / {len(total)}; "
        + ", ".join(f"{k} {n}" for k, n in others.items())
        + f"  ({time.perf_counter() - start:.0f} s)"
    )


if __name__ == "__main__":
    main()
