"""Recording and replay: a cassette is JSON Lines, one finished call per line.

A call is keyed by a SHA-256 of (model, messages, schema), so a replayed run answers
exactly the requests that were recorded and nothing else; a miss names the request.
Recorded runs can therefore be re-scored offline, with the recorded token counts and
latencies, long after the endpoint is gone.

A cassette recorded from a local model starts with a header line,
``{"header": {"format": "ggtp-cassette", "version": 1, "models": {MODEL: {...}}}}``, that
names each model's file, its SHA-256 and the settings it ran with. A path ending in
``.gz`` is read and written gzip-compressed (deterministic bytes: no name, no time).
A path ending in ``.sqlite`` (``.sqlite3``, ``.db``) is the call cache of
:mod:`ggtp.llm.cache`, which holds the same records: it replays like a JSON Lines file.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ggtp.io import write_text
from ggtp.llm.base import (
    CallStats,
    Check,
    Completion,
    CompletionShortcuts,
    LLMClient,
    LoggedClient,
    Message,
    Schema,
    answer_problem,
)
from ggtp.llm.errors import LLMConfigError, LLMOutputError, ReplayMissError
from ggtp.llm.jsonschema import check_schema


def request_key(model: str, messages: Sequence[Message], schema: Schema | None) -> str:
    """Stable hash of a request: the same model, messages and schema give the same key."""
    canon = json.dumps(
        {"model": model, "messages": list(messages), "schema": schema},
        sort_keys=True,
        ensure_ascii=False,
        separators=(",", ":"),
    )
    return hashlib.sha256(canon.encode("utf-8")).hexdigest()


def call_record(
    key: str,
    model: str,
    messages: Sequence[Message],
    schema: Schema | None,
    text: str,
    value: Any,
    stats: dict[str, Any],
) -> dict[str, Any]:
    """A finished call as a cassette line holds it (the call cache stores the same)."""
    return {
        "key": key,
        "model": model,
        "messages": list(messages),
        "schema": schema,
        "text": text,
        "value": value,
        "stats": stats,
    }


def recorded_completion(
    rec: dict[str, Any], model: str, schema: Schema | None, check: Check | None, *, cached: bool
) -> Completion:
    """A record's answer, checked again against this request's schema and check, with the
    stats it was recorded with, marked cached (the call cache) or replayed (a cassette)."""
    value = rec.get("value")
    if schema is not None:
        value, problem = answer_problem(rec["text"], schema, check)
        if problem is not None:
            answer = "cached answer" if cached else "replay: recorded answer"
            raise LLMOutputError(f"{answer} {rec['key'][:12]} is invalid: {problem}")
    s = rec.get("stats") or {}
    stats = CallStats(
        model=model,
        kind=s.get("kind", "json" if schema is not None else "text"),
        prompt_tokens=s.get("prompt_tokens"),
        completion_tokens=s.get("completion_tokens"),
        latency_s=s.get("latency_s", 0.0),
        attempts=s.get("attempts", 1),
        replayed=not cached,
        cached=cached,
    )
    return Completion(text=rec["text"], value=value, stats=stats)


class Cassette:
    """The recorded calls of one file, held in memory; ``save`` rewrites it atomically."""

    def __init__(self, path: str | Path, *, must_exist: bool) -> None:
        self.path = Path(path)
        self._records: dict[str, dict[str, Any]] = {}
        self.header: dict[str, Any] = {}
        self._lock = threading.Lock()
        if not self.path.exists():
            if must_exist:
                raise LLMConfigError(f"replay: no cassette at {self.path}")
            return
        from ggtp.llm.cache import CallCache, is_sqlite

        if is_sqlite(self.path):
            for rec in CallCache(self.path, must_exist=True).records():
                if not (rec.get("stats") or {}).get("error"):  # a failed call replays as a miss
                    self._records.setdefault(rec["key"], rec)
            return
        for n, line in enumerate(self._read_text().splitlines(), start=1):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                if "header" in rec and "key" not in rec:
                    self.header = dict(rec["header"])
                    continue
                self._records[rec["key"]] = rec
            except (json.JSONDecodeError, KeyError, TypeError, ValueError, RecursionError):
                raise LLMConfigError(f"{self.path}:{n}: not a cassette record") from None

    @property
    def compressed(self) -> bool:
        return self.path.suffix == ".gz"

    def _read_text(self) -> str:
        from ggtp.io import read_user_text

        if not self.compressed:
            return read_user_text(self.path, "cassette", LLMConfigError)
        try:
            return gzip.decompress(self.path.read_bytes()).decode("utf-8")
        except (OSError, EOFError, UnicodeDecodeError) as exc:
            raise LLMConfigError(f"cannot read cassette {self.path}: {exc}") from None

    def add_model_info(self, info: dict[str, Any]) -> None:
        """Name a model's file, hash and settings in the header (kept on save)."""
        with self._lock:
            if not self.header:
                self.header = {"format": "ggtp-cassette", "version": 1, "models": {}}
            self.header.setdefault("models", {})[str(info["model"])] = info

    def __len__(self) -> int:
        return len(self._records)

    @property
    def models(self) -> list[str]:
        with self._lock:
            return sorted({r["model"] for r in self._records.values()})

    def get(self, key: str) -> dict[str, Any] | None:
        with self._lock:
            return self._records.get(key)

    def put(self, record: dict[str, Any]) -> None:
        with self._lock:
            self._records[record["key"]] = record

    def save(self) -> Path:
        """Write every record, sorted by key, so the file's order never depends on timing."""
        from ggtp.llm.cache import CallCache, is_sqlite

        if is_sqlite(self.path):
            cache = CallCache(self.path)
            with self._lock:
                for rec in self._records.values():
                    cache.put(rec)
            return self.path
        with self._lock:
            rows = [self._records[k] for k in sorted(self._records)]
            if self.header:
                rows.insert(0, {"header": self.header})
        text = "".join(json.dumps(r, sort_keys=True, ensure_ascii=False) + "\n" for r in rows)
        if self.compressed:
            from ggtp.io import write_bytes

            data = gzip.compress(text.encode("utf-8"), compresslevel=9, mtime=0)
            return write_bytes(self.path, data)
        return write_text(self.path, text)


class RecordingClient(CompletionShortcuts):
    """Wraps a live client and records each finished call into a cassette.

    The cassette is saved every ``checkpoint_every`` new calls and on ``close()``, so an
    interrupted run keeps what it paid for (each save is atomic).
    """

    def __init__(self, inner: LLMClient, path: str | Path, checkpoint_every: int = 25) -> None:
        self.inner = inner
        self.model = inner.model
        self.cassette = Cassette(path, must_exist=False)
        info = getattr(inner, "model_info", None)
        model = info() if callable(info) else None
        if model:
            self.cassette.add_model_info(model)
        self.checkpoint_every = checkpoint_every
        self._new = 0
        self._lock = threading.Lock()

    @property
    def calls(self) -> list[CallStats]:
        return self.inner.calls

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        done = self.inner.complete(messages, schema, check)
        key = request_key(self.model, messages, schema)
        stats = done.stats.to_dict()
        self.cassette.put(
            call_record(key, self.model, messages, schema, done.text, done.value, stats)
        )
        with self._lock:
            self._new += 1
            due = self._new % self.checkpoint_every == 0
        if due:
            self.cassette.save()
        return done

    def close(self) -> None:
        if self._new:
            self.cassette.save()


class ReplayClient(LoggedClient):
    """Answers from a cassette only; never touches the network.

    A cassette recorded from one model replays as that model (so KB entries keep their
    ``llm:<model>`` source); one holding several models needs ``replay:FILE#MODEL``.
    """

    def __init__(self, path: str | Path, model: str | None = None) -> None:
        super().__init__()
        self.cassette = Cassette(path, must_exist=True)
        models = self.cassette.models
        if model is None:
            if len(models) != 1:
                held = ", ".join(models) or "none"
                raise LLMConfigError(
                    f"replay: {path} holds models [{held}]; pick one with replay:{path}#MODEL"
                )
            model = models[0]
        elif model not in models:
            raise LLMConfigError(f"replay: {path} holds no calls of model {model!r}")
        self.model = model

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        if schema is not None:
            check_schema(schema)
        key = request_key(self.model, messages, schema)
        rec = self.cassette.get(key)
        if rec is None:
            last = messages[-1]["content"] if messages else ""
            flat = " ".join(last.split())[:100]
            raise ReplayMissError(
                f"replay: {self.cassette.path} has no recorded answer for "
                f"{'a JSON' if schema else 'a text'} request {key[:12]} to {self.model} "
                f"(last message: {flat!r}); record it with --record"
            )
        done = recorded_completion(rec, self.model, schema, check, cached=False)
        self.log_call(done.stats)
        return done
