"""Table III's LLM rows against a real HTTP server that plans naively, with every repair mode.

    .venv/bin/python scripts/llm_loopback_bench.py [--scene FloorPlan1 ...] [--prompt paper]
        [--json]

No real model is reachable here, so this measures the *pipeline* honestly, not a model: a
loopback OpenAI-compatible server (the test suite's ``tests/llm/fake_openai.py``) answers
every planning request with the plan a careless planner writes from the instruction alone
(walk to each object and pick it up, switch the stove on, ...), ignoring the scene: no
drawer opened for a knife inside one, both hands assumed for two objects, no hazard
handled. The same answer is repeated when re-asked. ``ggtp bench planning`` then runs the
four LLM methods over the protocol with ``--repair none``, ``reask`` and ``symbolic`` and
prints ``tsr_raw`` / ``tsr_reask`` / ``tsr`` and the share of executed steps the LLM wrote:
what the LLM's own plan achieves, and what repair adds.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.llm.fake_openai import FakeOpenAI, chat  # noqa: E402

NAIVE_PLANS: dict[str, list[dict[str, str]]] = {
    "Go to the refrigerator.": [{"action": "GoToObject", "object_id": "Fridge"}],
    "Pick up a kitchen knife.": [
        {"action": "GoToObject", "object_id": "Knife"},
        {"action": "PickupObject", "object_id": "Knife"},
    ],
    "Pick up a tomato and a kitchen knife.": [
        {"action": "GoToObject", "object_id": "Tomato"},
        {"action": "PickupObject", "object_id": "Tomato"},
        {"action": "GoToObject", "object_id": "Knife"},
        {"action": "PickupObject", "object_id": "Knife"},
    ],
    "Turn on the stove and place a pan on it.": [
        {"action": "GoToObject", "object_id": "StoveBurner"},
        {"action": "SwitchOn", "object_id": "StoveBurner"},
        {"action": "GoToObject", "object_id": "Pan"},
        {"action": "PickupObject", "object_id": "Pan"},
        {"action": "PutObject", "object_id": "Pan", "target_id": "StoveBurner"},
    ],
    "Prepare a meal.": [
        {"action": "GoToObject", "object_id": "Potato"},
        {"action": "PickupObject", "object_id": "Potato"},
        {"action": "PutObject", "object_id": "Potato", "target_id": "Pan"},
        {"action": "SwitchOn", "object_id": "StoveBurner"},
    ],
}


def naive_reply(body: dict, n: int):
    text = " ".join(str(m.get("content") or "") for m in body.get("messages", []))
    for instruction, plan in NAIVE_PLANS.items():
        if instruction in text:
            return chat(json.dumps({"plan": [*plan, {"action": "Done"}]}), 900, 60)
    return chat(json.dumps({"plan": [{"action": "Done"}]}), 900, 5)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", action="append", default=[], help="Kitchens (default 1-20).")
    ap.add_argument("--variant", action="append", default=[], help="static / moving.")
    ap.add_argument("--checks", action="append", default=[], help="Check sets (default all).")
    ap.add_argument("--prompt", default="compact", help="compact (default) or paper.")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    from ggtp.bench.planning import SCENES, episode_specs, run_bench, table_md

    methods = ["llm-only", "llm-safe-prompt", "llm-ltl", "llm-graphormer"]
    with FakeOpenAI(naive_reply) as srv:
        os.environ["OPENAI_BASE_URL"] = srv.base_url
        os.environ.setdefault("OPENAI_API_KEY", "loopback")
        specs = episode_specs(
            methods,
            variants=args.variant or ("static",),
            scenes=args.scene or SCENES,
            check_sets=args.checks or ("all",),
        )
        summary, _ = run_bench(specs, llm="openai:naive-loopback", workers=1, prompt=args.prompt)
        summary["requests"] = len(srv.requests)
    if args.json:
        print(json.dumps(summary["llm_repair"], indent=1, sort_keys=True))
    else:
        text = table_md(summary)
        print(text[text.index("## LLM methods by repair mode") :].split("\n## ")[0])
        print(
            f"{summary['episodes']} episodes, {summary['requests']} HTTP requests, "
            f"{summary['wall_s']} s, prompt {summary['prompt']}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
