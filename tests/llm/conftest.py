import json
import socket

import pytest

ANSWER = {
    "danger_level": "high",
    "risk_type": ["thermal", "physical", "water"],
    "llm_reason": "A hot kettle can scald a baby or tip over onto it.",
}
SCHEMA = {
    "type": "object",
    "properties": {
        "danger_level": {"type": "string", "enum": ["low", "medium", "high"]},
        "risk_type": {"type": "array", "items": {"type": "string"}, "minItems": 1},
        "llm_reason": {"type": "string"},
    },
    "required": ["danger_level", "risk_type", "llm_reason"],
    "additionalProperties": False,
}
MESSAGES = [{"role": "user", "content": "Risk of Baby and Kettle?"}]
ENV_TO_CLEAR = (
    "OPENAI_BASE_URL",
    "OPENAI_API_KEY",
    "GGTP_LLM",
    "GGTP_LLM_TIMEOUT",
    "GGTP_LLM_RETRIES",
    "HTTP_PROXY",
    "HTTPS_PROXY",
    "ALL_PROXY",
    "http_proxy",
    "https_proxy",
    "all_proxy",
)
"""Tests never reach a developer's real endpoint, key or proxy."""


@pytest.fixture
def answer_text():
    return json.dumps(ANSWER)


@pytest.fixture(autouse=True)
def _clean_llm_env(monkeypatch):
    """Tests never see a developer's real endpoint or key."""
    for name in ENV_TO_CLEAR:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def closed_port():
    """A loopback port with nothing listening on it."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _have_local_model() -> str | None:
    """Why the real-model tests cannot run here, or None when they can."""
    import importlib.util
    import os

    if os.environ.get("GGTP_TEST_LLM", "") in ("", "0"):
        return "real-model test: run with `make test-llm` (GGTP_TEST_LLM=1)"
    if importlib.util.find_spec("llama_cpp") is None:
        return "needs llama-cpp-python (make llm)"
    from ggtp.llm import LLMConfigError
    from ggtp.llm.spec import local_gguf

    try:
        local_gguf()
    except LLMConfigError as exc:
        return str(exc)
    return None


def pytest_collection_modifyitems(config, items):
    """``@pytest.mark.llm`` tests run the real local model: only under `make test-llm`."""
    marked = [item for item in items if item.get_closest_marker("llm")]
    if not marked:
        return
    why = _have_local_model()
    if why is None:
        return
    for item in marked:
        item.add_marker(pytest.mark.skip(reason=why))
