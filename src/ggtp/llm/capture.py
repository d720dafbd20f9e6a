"""A client that answers nothing: it stops a run at its first LLM request and hands it over.

``ggtp llm prompt`` and ``--dry-run`` need the exact request a method sends, built by the
same code path as a real run (scene, start pose, notice, shield); running that path with
this client and catching :class:`FirstRequest` gives it without a model.
"""

from __future__ import annotations

from collections.abc import Sequence

from ggtp.llm.base import CallStats, Check, Completion, CompletionShortcuts, Message, Schema


class FirstRequest(Exception):  # noqa: N818 - a control-flow signal, not an error
    """Raised by :class:`CaptureClient` with the request it was sent."""

    def __init__(self, messages: list[Message], schema: Schema | None) -> None:
        super().__init__("first LLM request captured")
        self.messages = messages
        self.schema = schema


class CaptureClient(CompletionShortcuts):
    """Raise :class:`FirstRequest` on the first call (no network, no model)."""

    def __init__(self, model: str = "capture") -> None:
        self.model = model

    @property
    def calls(self) -> list[CallStats]:
        return []

    def complete(
        self, messages: Sequence[Message], schema: Schema | None = None, check: Check | None = None
    ) -> Completion:
        raise FirstRequest([dict(m) for m in messages], schema)
