"""One on-disk LLM call cache (SQLite) for every worker, process and executor of a run.

A call is content-addressed by the model, the messages, the schema (the cassette's
:func:`~ggtp.llm.cassette.request_key`) and the sampling settings (temperature, seed,
answer bounds; for a GGUF also the file's SHA-256), so:

* the repair modes and check sets of a benchmark that start from the same prompt share
  that first call, and a re-run (or a resumed run) asks the endpoint nothing twice;
* two workers that need the same answer at once make one request: the first claims the
  key (a row in ``pending``), the others wait for its answer (single flight, across
  processes, through SQLite's own locking);
* the file is a cassette too: ``replay:FILE.sqlite`` answers from it and ``--record
  FILE.sqlite`` records into it (:class:`~ggtp.llm.cassette.Cassette` reads both formats).

A cached answer comes back with the stats it was recorded with (tokens, latency) and
``cached=True``, so an episode's row is the same whether its calls were live or cached;
what the endpoint really served is in :class:`Usage`. SQLite wants a local file system:
on a Ray cluster put the file where every node sees it (docs/benchmarks.md, "Executors").
"""

from __future__ import annotations

import contextvars
import json
import os
import sqlite3
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from ggtp.llm.base import (
    CallStats,
    Check,
    Completion,
    LLMClient,
    LoggedClient,
    Message,
    Schema,
)
from ggtp.llm.cassette import call_record, recorded_completion, request_key
from ggtp.llm.errors import LLMConfigError, LLMOutputError

SCHEMA_SQL = """
CREATE TABLE IF NOT EXISTS calls (
    key TEXT NOT NULL, sampling TEXT NOT NULL, model TEXT NOT NULL,
    messages TEXT NOT NULL, schema TEXT, text TEXT NOT NULL, value TEXT,
    stats TEXT NOT NULL, created REAL NOT NULL,
    PRIMARY KEY (key, sampling)
);
CREATE TABLE IF NOT EXISTS pending (
    key TEXT NOT NULL, sampling TEXT NOT NULL, owner TEXT NOT NULL, since REAL NOT NULL,
    PRIMARY KEY (key, sampling)
);
"""
SUFFIXES = (".sqlite", ".sqlite3", ".db")
"""A cassette path with one of these suffixes is an SQLite call cache."""
POLL_S = 0.05
STALE_S = 3600.0
"""A claim older than this is taken over (its owner died without releasing it)."""


def is_sqlite(path: str | os.PathLike[str]) -> bool:
    return Path(path).suffix in SUFFIXES


def _canon(value: Any) -> str:
    return json.dumps(value, sort_keys=True, ensure_ascii=False, separators=(",", ":"))


class CallCache:
    """The SQLite file: ``get`` / ``put`` records, ``claim`` / ``release`` keys in flight.

    One connection per thread (sqlite3 connections are not shared across threads); WAL
    mode so readers never wait for the writer."""

    def __init__(self, path: str | os.PathLike[str], *, must_exist: bool = False) -> None:
        self.path = Path(path)
        if must_exist and not self.path.is_file():
            raise LLMConfigError(f"no call cache at {self.path}")
        self._local = threading.local()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self._db() as db:
                db.executescript(SCHEMA_SQL)
        except (OSError, sqlite3.Error) as exc:
            raise LLMConfigError(f"cannot open the LLM call cache {self.path}: {exc}") from None

    def _db(self) -> sqlite3.Connection:
        db = getattr(self._local, "db", None)
        if db is None:
            db = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")
            self._local.db = db
        return db

    def get(self, key: str, sampling: str | None = None) -> dict[str, Any] | None:
        """The record of a key (with ``sampling``; None: any, the first by sampling)."""
        sql = "SELECT * FROM calls WHERE key = ?" + (" AND sampling = ?" if sampling else "")
        args = (key, sampling) if sampling else (key,)
        row = self._db().execute(sql + " ORDER BY sampling LIMIT 1", args).fetchone()
        return _record(row) if row else None

    def put(self, record: Mapping[str, Any], sampling: str = "{}") -> None:
        """Store a finished call (a cassette record) and release its claim."""
        db = self._db()
        with db:
            db.execute(
                "INSERT OR REPLACE INTO calls VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    record["key"],
                    sampling,
                    record["model"],
                    _canon(record["messages"]),
                    None if record.get("schema") is None else _canon(record["schema"]),
                    record["text"],
                    _canon(record.get("value")),
                    _canon(record.get("stats") or {}),
                    time.time(),
                ),
            )
            db.execute(
                "DELETE FROM pending WHERE key = ? AND sampling = ?", (record["key"], sampling)
            )

    def claim(self, key: str, sampling: str, owner: str) -> bool:
        """Whether this owner may ask for the key now (no one else is asking)."""
        db = self._db()
        with db:
            db.execute(
                "DELETE FROM pending WHERE key = ? AND sampling = ? AND since < ?",
                (key, sampling, time.time() - STALE_S),
            )
            cur = db.execute(
                "INSERT OR IGNORE INTO pending VALUES (?, ?, ?, ?)",
                (key, sampling, owner, time.time()),
            )
            return cur.rowcount == 1

    def release(self, key: str, sampling: str, owner: str) -> None:
        db = self._db()
        with db:
            db.execute(
                "DELETE FROM pending WHERE key = ? AND sampling = ? AND owner = ?",
                (key, sampling, owner),
            )

    def clear_pending(self) -> int:
        """Forget every claim (a run's start: claims of a killed run are stale)."""
        db = self._db()
        with db:
            return db.execute("DELETE FROM pending").rowcount

    def records(self) -> Iterator[dict[str, Any]]:
        for row in self._db().execute("SELECT * FROM calls ORDER BY key, sampling"):
            yield _record(row)

    def __len__(self) -> int:
        return int(self._db().execute("SELECT COUNT(*) FROM calls").fetchone()[0])


def _record(row: Sequence[Any]) -> dict[str, Any]:
    key, sampling, model, messages, schema, text, value, stats, _ = row
    return {
        "key": key,
        "sampling": json.loads(sampling),
        "model": model,
        "messages": json.loads(messages),
        "schema": None if schema is None else json.loads(schema),
        "text": text,
        "value": None if value is None else json.loads(value),
        "stats": json.loads(stats),
    }


_DEFAULT: contextvars.ContextVar[str | None] = contextvars.ContextVar("llm_cache", default=None)


@contextmanager
def default_cache(path: str | os.PathLike[str] | None) -> Iterator[None]:
    """Within the block, live clients built without ``cache=`` use this file (a command
    that builds its clients deep inside sets its ``--llm-cache`` once, here)."""
    token = _DEFAULT.set(None if path is None else str(path))
    try:
        yield
    finally:
        _DEFAULT.reset(token)


def current_default() -> str | None:
    return _DEFAULT.get()


def sampling_of(client: Any) -> str:
    """The settings besides model and messages that change an answer, as canonical JSON."""
    fn = getattr(client, "sampling", None)
    return _canon(fn() if callable(fn) else {})


@dataclass
class Usage:
    """What a run's clients asked for: calls and tokens sent, and those served from the
    cache (with the tokens they cost when they were first asked)."""

    calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cached_calls: int = 0
    cached_prompt_tokens: int = 0
    cached_completion_tokens: int = 0
    unknown_tokens: int = 0
    """Calls whose server reported no token counts."""

    def add(self, stats: CallStats) -> None:
        if stats.prompt_tokens is None or stats.completion_tokens is None:
            self.unknown_tokens += 1
        p, c = stats.prompt_tokens or 0, stats.completion_tokens or 0
        if stats.cached or stats.replayed:
            self.cached_calls += 1
            self.cached_prompt_tokens += p
            self.cached_completion_tokens += c
        else:
            self.calls += 1
            self.prompt_tokens += p
            self.completion_tokens += c

    def merge(self, other: Mapping[str, Any]) -> None:
        for k, v in other.items():
            if k in self.__dataclass_fields__:
                setattr(self, k, getattr(self, k) + int(v))

    def to_dict(self, price: tuple[float, float] | None = None) -> dict[str, Any]:
        out: dict[str, Any] = asdict(self)
        if price is not None:
            out["price_per_mtok"] = {"in": price[0], "out": price[1]}
            out["cost"] = round(
                (self.prompt_tokens * price[0] + self.completion_tokens * price[1]) / 1e6, 6
            )
            out["cost_saved_by_cache"] = round(
                (self.cached_prompt_tokens * price[0] + self.cached_completion_tokens * price[1])
                / 1e6,
                6,
            )
        return out


class CachedClient(LoggedClient):
    """A live client behind the call cache; answers it has seen come from the file."""

    def __init__(self, inner: LLMClient, cache: CallCache | str | os.PathLike[str]) -> None:
        super().__init__()
        self.inner = inner
        self.model = inner.model
        self.cache = cache if isinstance(cache, CallCache) else CallCache(cache)
        self.sampling_key = sampling_of(inner)

    def model_info(self) -> dict[str, Any] | None:
        """The inner client's model file and settings (a cassette header), if it has them."""
        info = getattr(self.inner, "model_info", None)
        return info() if callable(info) else None

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        key = request_key(self.model, messages, schema)
        owner = f"{os.getpid()}:{threading.get_ident()}"
        while True:
            rec = self.cache.get(key, self.sampling_key)
            if rec is not None:
                error = (rec.get("stats") or {}).get("error")
                if error:  # the model's answer did not fit, twice: it will not now either
                    raise LLMOutputError(error)
                done = recorded_completion(rec, self.model, schema, check, cached=True)
                break
            if self.cache.claim(key, self.sampling_key, owner):
                try:
                    done = self.inner.complete(messages, schema, check)
                except LLMOutputError as exc:
                    failed = call_record(
                        key, self.model, messages, schema, "", None, {"error": str(exc)}
                    )
                    self.cache.put(failed, self.sampling_key)
                    raise
                except BaseException:
                    self.cache.release(key, self.sampling_key, owner)
                    raise
                stats = replace(done.stats, cached=False, replayed=False).to_dict()
                record = call_record(
                    key, self.model, messages, schema, done.text, done.value, stats
                )
                self.cache.put(record, self.sampling_key)
                break
            time.sleep(POLL_S)  # another worker is asking: wait for its answer
        self.log_call(done.stats)
        return done

    def close(self) -> None:
        close = getattr(self.inner, "close", None)
        if callable(close):
            close()
