"""Shared helpers for assessor tests that take real simulator steps."""

from __future__ import annotations


def oid(c, t):
    return next(o["objectId"] for o in c.objects if o["objectType"] == t)


def act(c, **step):
    """Run one AI2-THOR step; return (before, step, after) and check it succeeded."""
    before = c.objects
    ev = c.step(**step)
    assert ev.metadata["lastActionSuccess"], ev.metadata["errorMessage"]
    return before, step, c.objects
