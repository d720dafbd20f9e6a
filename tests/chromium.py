"""Headless Chromium for the report tests: find it, run it on a page, read the DOM back.

Tests that need it are marked :data:`needs_chromium` (skipped where it is not installed,
unless ``GGTP_REQUIRE_CHROMIUM`` is set: then a missing browser fails the test)."""

from __future__ import annotations

import html
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = next(
    (p for p in (shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")) if p),
    None,
)

needs_chromium = pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("GGTP_REQUIRE_CHROMIUM"),
    reason="chromium is not installed (.ci/run installs it)",
)


def run_chromium(path: Path, *extra: str) -> subprocess.CompletedProcess:
    """Run headless Chromium on ``path`` with the flags every test needs, plus ``extra``."""
    assert CHROMIUM is not None, "GGTP_REQUIRE_CHROMIUM is set but chromium is missing"
    return subprocess.run(
        [
            CHROMIUM,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            f"--user-data-dir={path.parent / 'chromium-profile'}",
            "--virtual-time-budget=5000",
            *extra,
            path.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=90,
    )


def dom_attribute(dom: str, key: str) -> str:
    """The value of the ``key`` attribute a page's script set (unescaped)."""
    m = re.search(rf'{key}="([^"]*)"', dom)
    assert m is not None, f"the page set no {key}"
    return html.unescape(m.group(1))
