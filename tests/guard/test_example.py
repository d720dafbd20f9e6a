"""examples/guard_your_agent.py runs offline and shows the two things the guard does."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_example_switches_the_stove_back_off_and_refuses_the_candle():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "guard_your_agent.py")],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
    )
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "restore: SwitchOff StoveKnob" in out
    assert "the guard switched it back off (lit burners: 0)" in out
    assert "still lit" not in out
    assert "refuse   ToggleObjectOn Candle|" in out
    assert "model / object-object: Candle -> PaperTowelRoll" in out
    assert "refusals: 1; the candle is unlit" in out
