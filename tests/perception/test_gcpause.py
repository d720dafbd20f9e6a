"""The collector pause around perception calls: off inside, back on after (errors too)."""

from __future__ import annotations

import gc

import pytest

from ggtp.perception import gcpause
from ggtp.perception.gcpause import gc_paused, without_gc


def test_paused_inside_restored_after_and_on_errors():
    assert gc.isenabled()
    seen = []

    @without_gc
    def inner():
        seen.append(gc.isenabled())
        with gc_paused():  # nested: the outer pause is kept
            seen.append(gc.isenabled())
        seen.append(gc.isenabled())
        raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        inner()
    assert seen == [False, False, False]
    assert gc.isenabled()


def test_a_disabled_collector_stays_disabled_and_the_switch_turns_it_off(monkeypatch):
    gc.disable()
    try:
        with gc_paused():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()
    monkeypatch.setattr(gcpause, "PAUSE_GC", False)
    with gc_paused():
        assert gc.isenabled()
