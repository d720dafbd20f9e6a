"""A benchmark's results file, written one result at a time, so a run can resume.

Each finished episode is appended to ``OUT/episodes.jsonl`` as one JSON line, by one
``os.write`` of the whole line to a file opened ``O_APPEND``: a process killed at any point
(SIGKILL included) leaves every finished line whole, and at most a torn last line, which
:meth:`Journal.load` skips. Lines are keyed by their episode's spec (``key_of``), so
``--resume`` keeps the ones the run asks for, once each, and runs the rest. When the run
ends the caller rewrites the file atomically in the protocol's order.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any


def spec_key(fields: Mapping[str, Any]) -> str:
    """A stable key of a spec's fields (canonical JSON, SHA-256, 16 hex digits)."""
    canon = json.dumps(dict(fields), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canon.encode("utf-8")).hexdigest()[:16]


class Journal:
    """``OUT/NAME`` as an append-only log of result rows (``key_of(row)`` -> its spec key)."""

    def __init__(self, path: str | os.PathLike[str], key_of: Callable[[Mapping[str, Any]], str]):
        self.path = Path(path)
        self.key_of = key_of
        self._fd: int | None = None

    def load(self, wanted: Sequence[str]) -> dict[str, dict[str, Any]]:
        """The rows already written whose key is wanted (the first of each key; torn or
        foreign lines are skipped)."""
        want = set(wanted)
        return {k: v for k, v in self.load_all().items() if k in want}

    def load_all(self) -> dict[str, dict[str, Any]]:
        """Every whole row already written, the first of each key."""
        out: dict[str, dict[str, Any]] = {}
        if not self.path.is_file():
            return out
        for line in self.path.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                row = json.loads(line)
                out.setdefault(self.key_of(row), row)
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                continue
        return out

    def open(self, rows: Sequence[Mapping[str, Any]] = ()) -> None:
        """Start the log with ``rows`` (those a resumed run keeps), dropping anything else."""
        from ggtp.io import write_text

        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_text(self.path, "".join(_line(r) for r in rows))
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def append(self, row: Mapping[str, Any]) -> None:
        """One finished row, as one write."""
        if self._fd is None:
            raise RuntimeError("Journal.append before open")
        data = _line(row).encode("utf-8")
        written = os.write(self._fd, data)
        if written != len(data):  # a full disk: do not leave a torn line behind silently
            raise OSError(f"short write to {self.path} ({written} of {len(data)} bytes)")

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _line(row: Mapping[str, Any]) -> str:
    return json.dumps(row, sort_keys=True) + "\n"
