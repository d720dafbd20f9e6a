"""Fixtures of the perception tests."""

from __future__ import annotations

import pytest

from ggtp.scenes import load_scene
from ggtp.sim import Controller


@pytest.fixture
def c():
    """A fresh offline FloorPlan1 for tests that take real simulator steps."""
    return Controller(scene=load_scene("FloorPlan1"))
