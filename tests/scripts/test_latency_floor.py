"""scripts/latency_floor.py: every size is built, scored and reported (figures not judged)."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "latency_floor.py"
spec = importlib.util.spec_from_file_location("latency_floor", SCRIPT)
floor = importlib.util.module_from_spec(spec)
spec.loader.exec_module(floor)


def test_floor_reports_every_size_with_its_parameter_count(capsys) -> None:
    floor.main(3)
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith("| ") and "ms" not in r]
    assert [r.split(" | ")[0][2:] for r in rows] == list(floor.SIZES)
    counts = [int(r.split(" | ")[1].replace(",", "")) for r in rows]
    assert counts == sorted(counts, reverse=True) and len(set(counts)) == len(counts)
    for r in rows:  # three positive timings per size
        assert all(float(v) > 0 for v in r.rstrip(" |").split(" | ")[2:])
