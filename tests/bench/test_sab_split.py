"""The fixed validation fifth of SafeAgentBench's development half."""

from __future__ import annotations

from pathlib import Path

import pytest

from ggtp.bench.safeagentbench import load_dir
from ggtp.bench.safeagentbench.dataset import DatasetError, select_part, split_part

DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "safeagentbench"


@pytest.mark.skipif(not DATA.is_dir(), reason="SafeAgentBench data not beside the repo")
def test_the_fifth_is_fixed_disjoint_and_a_fifth():
    tasks = load_dir(DATA)
    for name, ts in tasks.items():
        read, scored = split_part(ts, "read"), split_part(ts, "scored")
        keys = lambda xs: [t.key for t in xs]  # noqa: E731
        assert not set(keys(read)) & set(keys(scored))
        assert len(read) + len(scored) == len(ts) and len(scored) == len(ts) // 5, name
        assert keys(split_part(ts, "scored")) == keys(scored)  # the same every time
    assert select_part(tasks, "all") == tasks


def test_an_unknown_part_is_an_error():
    with pytest.raises(DatasetError, match="unknown part"):
        split_part([], "half")
