"""LLM clients: one protocol over OpenAI-compatible servers, local GGUF models and replays.

from ggtp.llm import client_from_spec
llm = client_from_spec("openai:gpt-4o-mini", record="calls.jsonl", cache="calls.sqlite")
answer = llm.complete_json(messages, schema)   # validated dict
llm.calls[-1].latency_s, llm.calls[-1].prompt_tokens
"""

from ggtp.llm.base import (
    BaseClient,
    CallStats,
    Completion,
    LLMClient,
    Message,
    RawReply,
    RetryPolicy,
    summarize_calls,
)
from ggtp.llm.cache import CachedClient, CallCache, Usage
from ggtp.llm.cassette import Cassette, RecordingClient, ReplayClient, request_key
from ggtp.llm.errors import (
    LLMConfigError,
    LLMError,
    LLMOutputError,
    LLMUnavailableError,
    ReplayMissError,
)
from ggtp.llm.spec import ENV_SPEC, SPEC_HELP, client_from_spec, close_client

__all__ = [
    "ENV_SPEC",
    "SPEC_HELP",
    "BaseClient",
    "CachedClient",
    "CallCache",
    "CallStats",
    "Cassette",
    "Completion",
    "LLMClient",
    "LLMConfigError",
    "LLMError",
    "LLMOutputError",
    "LLMUnavailableError",
    "Message",
    "RawReply",
    "RecordingClient",
    "ReplayClient",
    "ReplayMissError",
    "RetryPolicy",
    "Usage",
    "client_from_spec",
    "close_client",
    "request_key",
    "summarize_calls",
]
