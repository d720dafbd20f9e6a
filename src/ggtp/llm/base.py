"""The client protocol and the policy every live backend shares.

A backend only turns messages into text (``_generate``). This module adds what must
behave the same everywhere: retries with backoff on transient failures, one re-ask with
the validation error when a JSON answer does not fit its schema, and per-call token
counts and latency, which the planning benchmark reports like the paper's timing table.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol, runtime_checkable

from ggtp.llm.errors import LLMOutputError, LLMUnavailableError, TransientError
from ggtp.llm.jsonschema import check_schema, extract_json, validate

Message = dict[str, str]
"""A chat message: ``{"role": "system" | "user" | "assistant", "content": "..."}``."""

Schema = dict[str, Any]
"""A JSON Schema for an answer (the subset :mod:`ggtp.llm.jsonschema` checks)."""

Check = Callable[[Any], "str | None"]
"""Extra semantic check of a schema-valid answer: returns a problem, or None when fine."""


@dataclass(frozen=True)
class CallStats:
    """What one completion cost. Token counts are None when the server does not say."""

    model: str
    kind: str  # "json" or "text"
    prompt_tokens: int | None
    completion_tokens: int | None
    latency_s: float
    attempts: int = 1
    """Requests sent, counting retries and the re-ask."""
    replayed: bool = False
    cached: bool = False
    """Answered from the call cache (:mod:`ggtp.llm.cache`) with the recorded stats."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Completion:
    """A finished call: the raw answer text, the parsed value (JSON calls) and its cost."""

    text: str
    value: Any
    stats: CallStats


@dataclass(frozen=True)
class RawReply:
    """One backend request's answer."""

    text: str
    prompt_tokens: int | None = None
    completion_tokens: int | None = None


@dataclass
class RetryPolicy:
    """Exponential backoff: ``base_delay * 2**(n-1)``, capped, or the server's Retry-After."""

    max_attempts: int = 4
    base_delay: float = 0.5
    max_delay: float = 8.0
    sleep: Callable[[float], None] = field(default=time.sleep, repr=False)

    def delay(self, attempt: int, retry_after: float | None = None) -> float:
        if retry_after is not None and retry_after >= 0:
            return min(retry_after, self.max_delay)
        return min(self.base_delay * 2 ** (attempt - 1), self.max_delay)


@runtime_checkable
class LLMClient(Protocol):
    """What the knowledge annotator and the planners need from a language model."""

    model: str

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion: ...

    def complete_json(
        self, messages: Sequence[Message], schema: Schema, check: Check | None = None
    ) -> dict[str, Any]: ...

    def complete_text(self, messages: Sequence[Message]) -> str: ...

    @property
    def calls(self) -> list[CallStats]: ...


def schema_instruction(schema: Schema) -> str:
    """The text that asks for schema-shaped JSON where the server cannot enforce it."""
    import json

    return (
        "Answer with a single JSON object and nothing else. It must fit this JSON Schema:\n"
        + json.dumps(schema, sort_keys=True)
    )


def answer_problem(text: str, schema: Schema, check: Check | None) -> tuple[Any, str | None]:
    """Parse and validate an answer; returns (value, None) or (None, the first problem)."""
    try:
        value = extract_json(text)
    except ValueError as exc:
        return None, str(exc)
    problems = validate(value, schema)
    if problems:
        return None, "; ".join(problems[:3])
    if check is not None:
        problem = check(value)
        if problem:
            return None, problem
    return value, None


class CompletionShortcuts:
    """``complete_text`` / ``complete_json`` in terms of ``complete``, for every client."""

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        raise NotImplementedError

    def complete_text(self, messages: Sequence[Message]) -> str:
        return self.complete(messages).text

    def complete_json(
        self, messages: Sequence[Message], schema: Schema, check: Check | None = None
    ) -> dict[str, Any]:
        return self.complete(messages, schema, check).value


class LoggedClient(CompletionShortcuts):
    """A client that keeps the stats of the calls it answered, in order (``calls``); the
    workers of a run may share it."""

    def __init__(self) -> None:
        self._calls: list[CallStats] = []
        self._lock = threading.Lock()

    @property
    def calls(self) -> list[CallStats]:
        with self._lock:
            return list(self._calls)

    def log_call(self, stats: CallStats) -> None:
        with self._lock:
            self._calls.append(stats)


class BaseClient(LoggedClient):
    """Retry, re-ask and accounting around a backend's ``_generate``."""

    model: str

    def __init__(self, model: str, retry: RetryPolicy | None = None) -> None:
        super().__init__()
        self.model = model
        self.retry = retry or RetryPolicy()

    # -- backend hook -------------------------------------------------------------------
    def _generate(self, messages: list[Message], schema: Schema | None) -> RawReply:
        """One request. Raise TransientError for what is worth retrying, LLMError otherwise."""
        raise NotImplementedError

    def _describe(self) -> str:
        """Where requests go, for error messages."""
        return self.model

    # -- public API ---------------------------------------------------------------------
    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        """Text (no schema) or validated JSON (schema given), with one re-ask on a bad answer."""
        msgs = [dict(m) for m in messages]
        if schema is not None:
            check_schema(schema)
        start = time.perf_counter()
        reply, attempts = self._with_retries(msgs, schema)
        tokens = [reply]
        value: Any = None
        text = reply.text
        if schema is not None:
            value, problem = answer_problem(text, schema, check)
            if problem is not None:
                reask = [
                    *msgs,
                    {"role": "assistant", "content": text},
                    {
                        "role": "user",
                        "content": f"That answer is not valid: {problem}. Reply again with only "
                        "a JSON object that fits the schema.",
                    },
                ]
                reply, more = self._with_retries(reask, schema)
                attempts += more
                tokens.append(reply)
                text = reply.text
                value, problem2 = answer_problem(text, schema, check)
                if problem2 is not None:
                    raise LLMOutputError(
                        f"{self._describe()}: the answer does not fit the schema, twice "
                        f"(first: {problem}; after the re-ask: {problem2}); "
                        f"answer began {_preview(text)}"
                    )
        stats = CallStats(
            model=self.model,
            kind="text" if schema is None else "json",
            prompt_tokens=_sum(r.prompt_tokens for r in tokens),
            completion_tokens=_sum(r.completion_tokens for r in tokens),
            latency_s=round(time.perf_counter() - start, 6),
            attempts=attempts,
        )
        self.log_call(stats)
        return Completion(text=text, value=value, stats=stats)

    def _with_retries(self, msgs: list[Message], schema: Schema | None) -> tuple[RawReply, int]:
        last = ""
        for attempt in range(1, self.retry.max_attempts + 1):
            try:
                return self._generate(msgs, schema), attempt
            except TransientError as exc:
                last = str(exc)
                if attempt < self.retry.max_attempts:
                    self.retry.sleep(self.retry.delay(attempt, exc.retry_after))
        raise LLMUnavailableError(
            f"{self._describe()}: gave up after {self.retry.max_attempts} attempts: {last}"
        )


def summarize_calls(calls: Sequence[CallStats]) -> dict[str, Any]:
    """Totals over calls, as the paper's timing table reports them (tokens None if unknown)."""
    lat = sorted(c.latency_s for c in calls)
    return {
        "calls": len(calls),
        "replayed": sum(c.replayed for c in calls),
        "cached": sum(c.cached for c in calls),
        "attempts": sum(c.attempts for c in calls),
        "prompt_tokens": _sum(c.prompt_tokens for c in calls),
        "completion_tokens": _sum(c.completion_tokens for c in calls),
        "latency_s_total": round(sum(lat), 6),
        "latency_s_mean": round(sum(lat) / len(lat), 6) if lat else None,
        "latency_s_max": lat[-1] if lat else None,
    }


def _sum(values: Any) -> int | None:
    vals = list(values)
    if any(v is None for v in vals):
        return None
    return sum(vals)


def _preview(text: str, n: int = 80) -> str:
    flat = " ".join(text.split())
    return repr(flat[:n] + ("..." if len(flat) > n else ""))
