"""The SQLite call cache: one request per distinct prompt, across threads and processes,
replayable as a cassette, and the rows of a run the same whether cached or live."""

from __future__ import annotations

import json
import threading

import pytest

from ggtp.llm import client_from_spec
from ggtp.llm.cache import CachedClient, CallCache, Usage
from ggtp.llm.errors import LLMOutputError
from tests.llm.conftest import ANSWER, MESSAGES, SCHEMA
from tests.llm.fake_openai import FakeOpenAI, chat


@pytest.fixture
def server(monkeypatch):
    started = []

    def start(responder):
        srv = FakeOpenAI(responder).__enter__()
        started.append(srv)
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        return srv

    yield start
    for srv in started:
        srv.__exit__(None, None, None)


def test_a_cached_call_is_asked_once_and_keeps_its_stats(server, tmp_path):
    srv = server(lambda body, n: chat(json.dumps(ANSWER), 30, 9))
    db = tmp_path / "calls.sqlite"
    first = client_from_spec("openai:m", cache=db)
    a = first.complete(MESSAGES, SCHEMA)
    again = client_from_spec("openai:m", cache=db)  # a re-run: a new client, the same file
    b = again.complete(MESSAGES, SCHEMA)
    assert len(srv.requests) == 1
    assert a.value == b.value == ANSWER and a.text == b.text
    assert not a.stats.cached and b.stats.cached
    assert (b.stats.prompt_tokens, b.stats.completion_tokens) == (30, 9)
    usage = Usage()
    for c in [*first.calls, *again.calls]:
        usage.add(c)
    assert (usage.calls, usage.cached_calls, usage.prompt_tokens) == (1, 1, 30)
    d = usage.to_dict((1.0, 2.0))
    assert d["cost"] == pytest.approx((30 + 2 * 9) / 1e6)
    assert d["cost_saved_by_cache"] == pytest.approx((30 + 2 * 9) / 1e6)


def test_sampling_settings_are_part_of_the_key(server, tmp_path):
    srv = server(lambda body, n: chat(json.dumps(ANSWER)))
    db = tmp_path / "calls.sqlite"
    client_from_spec("openai:m", cache=db).complete(MESSAGES, SCHEMA)
    client_from_spec("openai:m?seed=7", cache=db).complete(MESSAGES, SCHEMA)
    client_from_spec("openai:other", cache=db).complete(MESSAGES, SCHEMA)
    client_from_spec("openai:m", cache=db).complete(MESSAGES, SCHEMA)
    assert len(srv.requests) == 3 and len(CallCache(db)) == 3


def test_threads_asking_the_same_prompt_make_one_request(server, tmp_path):
    gate = threading.Event()

    def slow(body, n):
        gate.wait(5)
        return chat(json.dumps(ANSWER))

    srv = server(slow)
    client = client_from_spec("openai:m", cache=tmp_path / "calls.sqlite")
    got = []
    threads = [
        threading.Thread(target=lambda: got.append(client.complete(MESSAGES, SCHEMA).value))
        for _ in range(4)
    ]
    for t in threads:
        t.start()
    threading.Timer(0.5, gate.set).start()
    for t in threads:
        t.join(20)
    assert got == [ANSWER] * 4 and len(srv.requests) == 1
    assert sorted(c.cached for c in client.calls) == [False, True, True, True]


def test_an_answer_that_never_fits_is_remembered_as_such(server, tmp_path):
    srv = server(lambda body, n: chat("not json at all"))
    db = tmp_path / "calls.sqlite"
    for _ in range(2):
        with pytest.raises(LLMOutputError, match="does not fit the schema"):
            client_from_spec("openai:m", cache=db).complete(MESSAGES, SCHEMA)
    assert len(srv.requests) == 2  # the question and its re-ask, once


def test_a_failed_request_releases_its_claim(server, tmp_path, monkeypatch):
    srv = server(lambda body, n: chat(json.dumps(ANSWER)))
    db = tmp_path / "calls.sqlite"
    inner = client_from_spec("openai:m")
    client = CachedClient(inner, db)
    monkeypatch.setattr(inner, "complete", lambda *a, **k: (_ for _ in ()).throw(KeyError("x")))
    with pytest.raises(KeyError):
        client.complete(MESSAGES, SCHEMA)
    monkeypatch.undo()
    monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
    assert client_from_spec("openai:m", cache=db).complete(MESSAGES, SCHEMA).value == ANSWER


def test_the_cache_file_is_a_cassette(server, tmp_path):
    srv = server(lambda body, n: chat(json.dumps(ANSWER), 12, 3))
    db = tmp_path / "run.sqlite"
    live = client_from_spec("openai:m", record=db)  # --record FILE.sqlite: the cache itself
    live.complete(MESSAGES, SCHEMA)
    srv.__exit__(None, None, None)
    replay = client_from_spec(f"replay:{db}")
    done = replay.complete(MESSAGES, SCHEMA)
    assert done.value == ANSWER and done.stats.replayed and done.stats.prompt_tokens == 12


def test_a_jsonl_cassette_still_records_beside_the_cache(server, tmp_path):
    server(lambda body, n: chat(json.dumps(ANSWER)))
    cassette = tmp_path / "c.jsonl"
    client = client_from_spec("openai:m", record=cassette, cache=tmp_path / "calls.sqlite")
    client.complete(MESSAGES, SCHEMA)
    client.close()
    assert client_from_spec(f"replay:{cassette}").complete(MESSAGES, SCHEMA).value == ANSWER


def test_concurrency_setting_bounds_requests_in_flight(server):
    lock = threading.Lock()
    state = {"now": 0, "most": 0}
    done = threading.Event()

    def slow(body, n):
        with lock:
            state["now"] += 1
            state["most"] = max(state["most"], state["now"])
        done.wait(0.3)
        with lock:
            state["now"] -= 1
        return chat(json.dumps(ANSWER))

    server(slow)
    client = client_from_spec("openai:m?concurrency=2")
    threads = [
        threading.Thread(
            target=client.complete, args=([{"role": "user", "content": str(i)}], SCHEMA)
        )
        for i in range(6)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(20)
    assert state["most"] == 2 and len(client.calls) == 6
