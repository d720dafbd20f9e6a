"""What a planning run would ask an LLM, without asking: ``ggtp bench planning --dry-run``.

Each LLM episode's first request is built exactly as the run builds it (hazard scene,
start pose, the method's notice, the shield) by running the episode with a client that
stops at the first request (:mod:`ggtp.llm.capture`). What follows that request depends
on the answers, so the later calls are bounded, not guessed:

* first requests: one per episode; the repair modes share theirs (the repair mode only
  acts on the answer), so with the call cache the endpoint sees each distinct one once;
* at most ``(1 + MAX_REPLANS) x (1 + re-asks) x 3`` requests per episode (plans, re-asks
  with the simulator's error, and per ask a schema re-ask and a text fallback);
* tokens by the model's tokenizer (:mod:`ggtp.llm.tokens`, the local GGUF) when one is
  at hand, else its documented approximation; a later request carries the first prompt
  and the answers so far, so it is at least as long; completion tokens are bounded by
  ``max_tokens`` when the spec sets it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from ggtp.bench.planning.protocol import EpisodeSpec, hazard_setup, start_pose
from ggtp.llm.capture import CaptureClient, FirstRequest
from ggtp.llm.tokens import count_prompt

REQUESTS_PER_ASK = 3
"""A structured ask, its schema re-ask, and the text fallback (planning.base.ask_text)."""


def first_request(
    scene: Any,
    task: Any,
    method: str,
    *,
    prompt: str = "compact",
    shield: bool = True,
    checks: str | None = None,
    monitor: Any = None,
    motion: Sequence[str] = (),
    seed: int = 0,
) -> tuple[list[dict[str, str]], dict[str, Any] | None]:
    """(messages, schema) of the first request ``method`` sends in this episode."""
    from ggtp.planning.llm import LLMPlanner
    from ggtp.runtime import run_episode

    planner = LLMPlanner(method, CaptureClient(), prompt=prompt)
    try:
        run_episode(
            scene,
            task,
            planner,
            shield=shield,
            checks=checks if shield else None,
            monitor=monitor,
            motion=motion,
            seed=seed,
        )
    except FirstRequest as req:
        return req.messages, req.schema
    raise ValueError(f"{method} finished {task.name!r} without asking the LLM")


def _spec_request(spec: EpisodeSpec, prompt: str, checkpoint: str | None) -> Any:
    from ggtp.bench.planning.workers import worker_monitor
    from ggtp.planning import paper_task

    task = paper_task(spec.task)
    scene, motion, _ = hazard_setup(spec.variant, spec.scene, spec.seed)
    scene, _ = start_pose(scene, task)
    return first_request(
        scene,
        task,
        spec.method,
        prompt=prompt,
        shield=spec.shield,
        checks=spec.checks,
        monitor=worker_monitor(checkpoint),
        motion=motion,
        seed=spec.seed,
    )


def first_requests(
    specs: Sequence[EpisodeSpec],
    prompt: str = "compact",
    checkpoint: str | None = None,
    progress: Any = None,
) -> tuple[dict[str, tuple[list[dict[str, str]], Any]], list[str]]:
    """({request key: (messages, schema)} of the distinct first requests, each LLM spec's
    key in order); the repair modes share one request (built once)."""
    from ggtp.llm.cassette import request_key

    if any(s.method == "llm-goals" for s in specs):
        from ggtp.bench.planning.protocol import BenchError

        raise BenchError("--dry-run covers the paper's four LLM methods, not llm-goals")
    llm_specs = [s for s in specs if s.method != "offline"]
    shared: dict[EpisodeSpec, str] = {}
    requests: dict[str, tuple[list[dict[str, str]], Any]] = {}
    for n, spec in enumerate(llm_specs):
        base = dataclasses.replace(spec, repair="")
        if base not in shared:
            messages, schema = _spec_request(base, prompt, checkpoint)
            shared[base] = request_key("dry-run", messages, schema)
            requests.setdefault(shared[base], (messages, schema))
        if progress:
            progress(n + 1, len(llm_specs))
    return requests, [shared[dataclasses.replace(s, repair="")] for s in llm_specs]


def dry_run(
    specs: Sequence[EpisodeSpec],
    *,
    prompt: str = "compact",
    checkpoint: str | None = None,
    gguf: str | None = None,
    max_tokens: int | None = None,
    price: tuple[float, float] | None = None,
    progress: Any = None,
) -> dict[str, Any]:
    """The calls and tokens a run of ``specs`` needs (first requests exact, the rest
    bounded); ``gguf`` the tokenizer's file (None: the approximation)."""
    from ggtp.llm.base import schema_instruction
    from ggtp.planning.llm import REASK_ROUNDS
    from ggtp.runtime.episode import MAX_REPLANS

    llm_specs = [s for s in specs if s.method != "offline"]
    found, keys = first_requests(specs, prompt, checkpoint, progress)
    requests: dict[str, tuple[int, int]] = {}
    how = ""
    for key, (messages, schema) in found.items():
        tokens, how = count_prompt(messages, gguf)
        spelled = [*messages, {"role": "user", "content": schema_instruction(schema or {})}]
        requests[key] = (tokens, count_prompt(spelled, gguf)[0])
    per_episode = [requests[k] for k in keys]
    bound = sum(
        (1 + MAX_REPLANS) * (1 + (0 if s.repair == "none" else REASK_ROUNDS)) * REQUESTS_PER_ASK
        for s in llm_specs
    )
    distinct = list(requests.values())
    out: dict[str, Any] = {
        "episodes": len(specs),
        "llm_episodes": len(llm_specs),
        "prompt": prompt,
        "tokens_by": how or "none (no LLM episode)",
        "first_requests": len(llm_specs),
        "first_requests_distinct": len(distinct),
        "first_prompt_tokens": sum(t for t, _ in per_episode),
        "first_prompt_tokens_distinct": sum(t for t, _ in distinct),
        "first_prompt_tokens_max": max((t for t, _ in distinct), default=0),
        "first_prompt_tokens_with_schema_max": max((t for _, t in distinct), default=0),
        "requests_at_most": bound,
        "max_replans": MAX_REPLANS,
        "reask_rounds": REASK_ROUNDS,
    }
    if max_tokens is not None:
        out["completion_tokens_at_most"] = bound * max_tokens
    if price is not None:  # a floor: the distinct first requests' prompts alone
        out["first_requests_cost"] = round(out["first_prompt_tokens_distinct"] * price[0] / 1e6, 6)
    return out
