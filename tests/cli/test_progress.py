"""The long commands' progress: quiet under --json, plain lines with rate and time left in
a log (no terminal), the rate counted from where a resumed run starts."""

from __future__ import annotations

import re

from ggtp.cli.progress import per_file_bar, progress_bar


def test_quiet_prints_nothing(capsys):
    with progress_bar("episodes", 5, quiet=True) as advance:
        for i in range(6):
            advance(i)
    with per_file_bar("", quiet=True) as advance:
        advance("safe_detailed", 1, 2)
    captured = capsys.readouterr()
    assert captured.out == captured.err == ""


def test_a_log_gets_a_line_per_twentieth_with_rate_and_time_left(capsys):
    with progress_bar("episodes", 40, unit="episode") as advance:
        advance(10)  # a resumed run: 10 kept
        for i in range(11, 41):
            advance(i)
    lines = capsys.readouterr().err.splitlines()
    assert capsys.readouterr().out == ""
    assert 10 <= len(lines) <= 31 and lines[-1].startswith("episodes: 40/40 (")
    assert all(re.match(r"episodes: \d+/40 \([\d.]+ episode/s", x) for x in lines)
    assert "s left" in lines[1]
