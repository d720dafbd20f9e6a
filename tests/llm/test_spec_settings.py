"""Spec settings (``?n_ctx=...&timeout=...``), ``local`` and cassette headers; no model needed."""

import gzip
import importlib.util
import json
import sys

import pytest

from ggtp.llm import LLMConfigError, client_from_spec
from ggtp.llm.cassette import Cassette, RecordingClient, ReplayClient
from ggtp.llm.spec import local_gguf, parse_settings

from .conftest import MESSAGES


def test_settings_are_typed_and_checked():
    s = parse_settings("x", "n_ctx=4096&threads=2&timeout=2.5&grammar=0", "llamacpp")
    assert s == {"n_ctx": 4096, "threads": 2, "timeout": 2.5, "grammar": 0}
    with pytest.raises(LLMConfigError, match="unknown setting 'n_ctx'.*openai backend takes"):
        parse_settings("openai:m?n_ctx=1", "n_ctx=1", "openai")
    with pytest.raises(LLMConfigError, match="is not a int"):
        parse_settings("s", "n_ctx=big", "llamacpp")
    with pytest.raises(LLMConfigError, match="must be positive"):
        parse_settings("s", "timeout=0", "llamacpp")
    with pytest.raises(LLMConfigError, match="expected k=v"):
        parse_settings("s", "n_ctx", "llamacpp")


def test_openai_spec_carries_timeout_and_retries(monkeypatch):
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:9/v1")
    c = client_from_spec("openai:m?timeout=3&retries=2&max_tokens=64", timeout=50)
    assert (c.timeout, c.retry.max_attempts, c.max_tokens) == (3.0, 2, 64)
    c = client_from_spec("openai:m", timeout=50)  # no spec setting: --timeout wins
    assert c.timeout == 50 and c.retry.max_attempts == 4
    monkeypatch.setenv("GGTP_LLM_TIMEOUT", "7")
    assert client_from_spec("openai:m").timeout == 7


def test_local_without_a_model_says_how_to_install(monkeypatch):
    monkeypatch.delenv("GGTP_LOCAL_GGUF", raising=False)
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None)
    with pytest.raises(LLMConfigError, match="make llm"):
        local_gguf()


def test_local_finds_the_env_file(monkeypatch, tmp_path):
    f = tmp_path / "m.gguf"
    f.write_bytes(b"GGUF")
    monkeypatch.setenv("GGTP_LOCAL_GGUF", str(f))
    assert local_gguf() == f
    monkeypatch.setenv("GGTP_LOCAL_GGUF", str(tmp_path / "nope.gguf"))
    with pytest.raises(LLMConfigError, match="is not a file"):
        local_gguf()


def test_local_without_llama_cpp_is_a_clear_error(monkeypatch, tmp_path):
    f = tmp_path / "m.gguf"
    f.write_bytes(b"GGUF")
    monkeypatch.setenv("GGTP_LOCAL_GGUF", str(f))
    monkeypatch.setitem(sys.modules, "llama_cpp", None)  # import fails as if not installed
    with pytest.raises(LLMConfigError, match="llama-cpp-python is not installed"):
        client_from_spec("local?n_ctx=4096")
    with pytest.raises(LLMConfigError, match="unknown setting 'base_url'"):
        client_from_spec("local?base_url=x")


class _Fake:
    model = "fake"

    def __init__(self):
        from ggtp.llm.base import CallStats, Completion

        self._c = Completion('{"a": 1}', {"a": 1}, CallStats("fake", "json", 3, 2, 0.1))
        self.calls = []

    def complete(self, messages, schema=None, check=None):
        return self._c

    def model_info(self):
        return {"model": "fake", "file": "fake.gguf", "sha256": "0" * 64}


@pytest.mark.parametrize("name", ["c.jsonl", "c.jsonl.gz"])
def test_cassette_header_and_gzip_round_trip(tmp_path, name):
    path = tmp_path / name
    schema = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
    rec = RecordingClient(_Fake(), path)
    rec.complete(MESSAGES, schema)
    rec.close()
    raw = path.read_bytes()
    text = gzip.decompress(raw).decode() if name.endswith(".gz") else raw.decode()
    first = json.loads(text.splitlines()[0])
    assert first["header"]["models"]["fake"]["sha256"] == "0" * 64
    assert Cassette(path, must_exist=True).header == first["header"]
    again = ReplayClient(path)
    assert again.complete(MESSAGES, schema).value == {"a": 1}
    if name.endswith(".gz"):  # deterministic bytes: saving again changes nothing
        Cassette(path, must_exist=True).save()
        assert path.read_bytes() == raw


def test_llama_cpp_servers_500_on_json_schema_steps_down_to_json_mode_with_schema():
    """llama-cpp-python's server rejects response_format json_schema with a 500 that names
    the field; the client then asks for JSON mode with the schema (llama.cpp's extension)."""
    from .conftest import ANSWER, SCHEMA
    from .fake_openai import FakeOpenAI, Reply, chat

    error = {
        "error": {
            "message": "1 validation error: {'type': 'literal_error', 'loc': ('body', "
            "'response_format', 'type'), 'msg': \"Input should be 'text' or 'json_object'\"}"
        }
    }

    def responder(body, n):
        fmt = body.get("response_format", {})
        if fmt.get("type") == "json_schema":
            return Reply(status=500, body=error)
        return chat(json.dumps(ANSWER))

    with FakeOpenAI(responder) as srv:
        from ggtp.llm.openai_backend import OpenAIClient

        c = OpenAIClient("m", base_url=srv.base_url, api_key="k")
        assert c.complete_json(MESSAGES, SCHEMA) == ANSWER and c.mode == "json_object"
    formats = [r["body"].get("response_format") for r in srv.requests]
    assert formats[0]["type"] == "json_schema"
    assert formats[1] == {"type": "json_object", "schema": SCHEMA}


def test_openai_max_items_bounds_the_schema_sent_not_the_validation():
    from .fake_openai import FakeOpenAI, chat

    schema = {
        "type": "object",
        "properties": {"xs": {"type": "array", "items": {"type": "string"}}},
        "required": ["xs"],
    }
    with FakeOpenAI(lambda body, n: chat('{"xs": ["a", "b", "c"]}')) as srv:
        c = client_from_spec(f"openai:m?max_items=2&base_url={srv.base_url}")
        assert c.complete_json(MESSAGES, schema) == {"xs": ["a", "b", "c"]}
    sent = srv.requests[0]["body"]["response_format"]["json_schema"]["schema"]
    assert sent["properties"]["xs"]["maxItems"] == 2
    assert "maxItems" not in schema["properties"]["xs"]
