"""Every ```python block of README.md and docs/*.md runs as written.

A block runs in a fresh namespace, in a temporary working folder (snippets write ``out/``).
A block may be skipped only when it needs something this machine cannot give, said on the
line before it as ``<!-- snippet: skip (the reason) -->``; a skip without a reason fails.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FILES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```", re.M | re.S)
SKIP = re.compile(r"<!--\s*snippet:\s*skip\s*(?:\((?P<why>[^)]*)\))?\s*-->\s*$")


def snippets() -> list[tuple[str, str, str | None]]:
    """(file:line, code, skip reason or None) for each python block."""
    out = []
    for path in FILES:
        text = path.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
            skip = SKIP.search(before)
            why = None if skip is None else (skip.group("why") or "").strip()
            out.append((f"{path.relative_to(ROOT)}:{line}", m.group(1), why))
    return out


SNIPPETS = snippets()


def test_the_docs_have_snippets_and_every_skip_says_why():
    assert len(SNIPPETS) >= 10
    assert [where for where, _, why in SNIPPETS if why == ""] == []


@pytest.mark.parametrize(("where", "code", "why"), SNIPPETS, ids=[s[0] for s in SNIPPETS])
def test_snippet_runs_as_written(where, code, why, tmp_path, monkeypatch):
    if why is not None:
        pytest.skip(why)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, where, "exec"), {"__name__": "__snippet__"})  # noqa: S102
