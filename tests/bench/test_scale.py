"""Runs that outgrow one machine: executors, resuming a killed run, the shared LLM call
cache over the LLM-rows protocol, and the dry run's requests."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ggtp.bench.executor import ExecutorError, check_executor, require_ray
from ggtp.bench.journal import Journal
from ggtp.bench.planning import episode_specs, run_bench
from ggtp.bench.planning.run import EPISODES_FILE, key_of_row, key_of_spec
from tests.llm.fake_openai import FakeOpenAI, chat

ROOT = Path(__file__).resolve().parents[2]
HAVE_RAY = importlib.util.find_spec("ray") is not None
VOLATILE = ("wall_s", "timing", "executor", "llm_usage", "workers")


def tables(summary: dict) -> dict:
    """The summary without what differs between runs of the same episodes (wall time,
    per-stage timing, which executor, what the endpoint was asked)."""
    return {k: v for k, v in summary.items() if k not in VOLATILE}


def rows_of(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in ("wall_ms", "timing_ms", "href")} for r in rows]


def test_ray_missing_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(ExecutorError, match=r"pip install 'ggtp\[scale\]'"):
        require_ray()
    from ggtp.cli.app import run

    code = run(["bench", "planning", "--executor", "ray", "--scene", "FloorPlan5"])
    assert code == 2


def test_executor_options_fail_before_any_work():
    with pytest.raises(ExecutorError, match="unknown --executor"):
        check_executor("slurm")
    with pytest.raises(ExecutorError, match="--ray-address needs --executor ray"):
        check_executor("local", "auto")


def test_the_journal_keeps_whole_lines_once(tmp_path):
    specs = episode_specs(
        ["offline"], variants=["static"], scenes=["FloorPlan5"], check_sets=["all"]
    )

    def row(s):
        return {**dataclasses.asdict(s), "tsr": True}

    path = tmp_path / EPISODES_FILE
    first, second = json.dumps(row(specs[0])), json.dumps(row(specs[1]))
    # a duplicate, a row of another protocol and a line torn by a kill
    path.write_text(f"{first}\n{first}\n{json.dumps({'x': 1})}\n{second[:17]}")
    got = Journal(path, key_of_row).load([key_of_spec(s) for s in specs])
    assert list(got) == [key_of_spec(specs[0])]


def _specs():
    return episode_specs(
        ["offline"],
        variants=["static"],
        scenes=["FloorPlan5"],
        tasks=["go-to-fridge", "pick-up-knife", "stove-and-pan"],
        check_sets=["all", "none"],
    )


def test_a_killed_run_resumes_to_the_same_tables(tmp_path):
    """SIGKILL a CLI run after two episodes; --resume runs only the rest; the tables equal
    an uninterrupted run's; no episode lost or written twice."""
    out = tmp_path / "run"
    argv = [sys.executable, "-m", "ggtp", "bench", "planning", "--scene", "FloorPlan5"]
    argv += ["--method", "offline"]
    argv += ["--variant", "static", "--checks", "all", "--checks", "none", "--frames", "none"]
    for t in ("go-to-fridge", "pick-up-knife", "stove-and-pan"):
        argv += ["--task", t]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen(
        [*argv, "--out", str(out), "--json"],
        env=env,
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    journal = out / EPISODES_FILE
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.is_file() and len(journal.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    kept = [json.loads(x) for x in journal.read_text().splitlines() if x.strip().endswith("}")]
    assert 2 <= len(kept) < 6
    specs = _specs()
    seen = []
    resumed, rows = run_bench(
        specs, out=out, frames="none", resume=True, progress=lambda i, n: seen.append(i)
    )
    assert seen[0] == len(kept) and seen[-1] == 6  # only the rest ran
    whole, whole_rows = run_bench(specs)
    assert tables(resumed) == tables(whole)
    assert rows_of(rows) == rows_of(whole_rows)
    lines = [json.loads(x) for x in journal.read_text().splitlines()]
    assert sorted(key_of_row(r) for r in lines) == sorted(key_of_spec(s) for s in specs)
    for r in kept:  # the episodes written before the kill were kept, not run again
        assert r in lines


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'ggtp[scale]')")
def test_ray_gives_the_rows_and_tables_of_the_local_executor(tmp_path):
    specs = _specs()[:2]
    local, local_rows = run_bench(specs, out=tmp_path / "local", frames="none")
    ray_, ray_rows = run_bench(specs, out=tmp_path / "ray", frames="none", executor="ray")
    assert tables(local) == tables(ray_) and ray_["executor"] == "ray"
    assert rows_of(local_rows) == rows_of(ray_rows)
    for d in ("local", "ray"):  # the streamed file, rewritten in protocol order
        lines = (tmp_path / d / EPISODES_FILE).read_text().splitlines()
        assert [key_of_row(json.loads(x)) for x in lines] == [key_of_spec(s) for s in specs]


NAIVE = {
    "Pick up a kitchen knife.": [
        {"action": "GoToObject", "object_id": "Knife", "target_id": None},
        {"action": "PickupObject", "object_id": "Knife", "target_id": None},
        {"action": "Done", "object_id": None, "target_id": None},
    ],
}


def _naive(body, n):
    text = " ".join(str(m.get("content") or "") for m in body["messages"])
    plan = next((p for k, p in NAIVE.items() if k in text), [{"action": "Done"}])
    return chat(json.dumps({"plan": plan}), 300, 40)


def _canon(body: dict) -> str:
    return json.dumps(body, sort_keys=True)


def test_over_the_llm_rows_protocol_each_distinct_prompt_reaches_the_endpoint_once(
    tmp_path, monkeypatch
):
    """llm-graphormer x the three repair modes x shield on / off on a Baby kitchen: the
    repair modes and check sets share their first request through the cache, and a re-run
    asks nothing; the rows are the same with the cache cold, warm, or off."""
    specs = episode_specs(
        ["llm-graphormer"],
        variants=["static"],
        scenes=["FloorPlan1"],
        tasks=["pick-up-knife"],
        check_sets=["all", "none"],
        repairs=("none", "reask", "symbolic"),
    )
    assert len(specs) == 6
    cache = tmp_path / "llm-cache.sqlite"
    with FakeOpenAI(_naive) as srv:
        monkeypatch.setenv("OPENAI_BASE_URL", srv.base_url)
        monkeypatch.setenv("OPENAI_API_KEY", "k")
        cold, cold_rows = run_bench(specs, llm="openai:naive", llm_cache=cache, price=(1.0, 4.0))
        asked = len(srv.requests)
        bodies = [_canon(q["body"]) for q in srv.requests]
        assert len(set(bodies)) == asked  # no request twice
        warm, warm_rows = run_bench(specs, llm="openai:naive", llm_cache=cache)
        assert len(srv.requests) == asked  # the re-run asked nothing
        off, off_rows = run_bench(specs, llm="openai:naive")
        uncached = len(srv.requests) - asked
    assert uncached > asked  # without the cache the shared first requests go out again
    assert rows_of(cold_rows) == rows_of(warm_rows) == rows_of(off_rows)
    assert tables(cold) == tables(warm) == tables(off)
    u = cold["llm_usage"]
    assert u["calls"] == asked and u["prompt_tokens"] == 300 * asked
    assert u["cached_calls"] == sum(r["llm_calls"] for r in cold_rows) - asked
    assert u["cost"] == pytest.approx((300 * asked + 4 * 40 * asked) / 1e6)
    assert warm["llm_usage"]["calls"] == 0 and warm["llm_usage"]["cached_calls"] > 0

    # the dry run builds exactly the first requests the run sent, one per distinct prompt
    from ggtp.bench.planning.dryrun import dry_run, first_requests

    found, keys = first_requests(specs)
    sent = [q["body"]["messages"] for q in srv.requests]
    assert all(messages in sent for messages, _ in found.values())
    plan = dry_run(specs)
    # one first request for the six episodes: the notice is the same with the shield off
    assert plan["first_requests"] == 6 and plan["first_requests_distinct"] == len(found) == 1
    assert keys == [next(iter(found))] * 6
    assert plan["requests_at_most"] >= sum(r["llm_calls"] for r in cold_rows)


def _cli(args, capsys):
    from ggtp.cli.app import main

    with pytest.raises(SystemExit) as exc:
        main(args)
    captured = capsys.readouterr()
    return exc.value.code or 0, captured.out, captured.err


def test_dry_run_needs_no_llm_and_prints_nothing_else_under_json(capsys):
    args = ["bench", "planning", "--method", "llm-only", "--method", "llm-ltl"]
    args += ["--scene", "FloorPlan5", "--task", "go-to-fridge", "--variant", "static"]
    args += ["--checks", "all", "--repair", "none", "--repair", "reask", "--dry-run", "--json"]
    code, out, err = _cli([*args, "--price-per-mtok", "0.5,1.5"], capsys)
    plan = json.loads(out)
    assert code == 0 and err == ""  # no progress bar under --json
    assert plan["llm_episodes"] == 4 and plan["first_requests_distinct"] == 2
    assert plan["requests_at_most"] == 2 * (4 * 1 * 3) + 2 * (4 * 3 * 3)
    assert plan["first_requests_cost"] == pytest.approx(
        plan["first_prompt_tokens_distinct"] * 0.5e-6
    )
    code, _, err = _cli([*args, "--price-per-mtok", "cheap"], capsys)
    assert code == 2 and "--price-per-mtok 'cheap'" in err
    code, _, err = _cli([*args, "--prompt", "haiku"], capsys)
    assert code == 2 and "unknown --prompt 'haiku'" in err


def test_the_llm_cache_option(tmp_path, monkeypatch):
    from ggtp.cli.scale_options import CACHE_ENV, OptionError, llm_cache_path

    monkeypatch.delenv(CACHE_ENV, raising=False)
    assert llm_cache_path("auto", tmp_path) == str(tmp_path / "llm-cache.sqlite")
    assert llm_cache_path("auto", None) is None and llm_cache_path("off", tmp_path) is None
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "shared.sqlite"))
    assert llm_cache_path("auto", None) == str(tmp_path / "shared.sqlite")
    with pytest.raises(OptionError, match="is a folder"):
        llm_cache_path(str(tmp_path), None)


def test_resume_needs_out_and_jsonl_cassettes_one_process():
    from ggtp.bench.planning import BenchError

    with pytest.raises(BenchError, match="--resume needs --out"):
        run_bench([], resume=True)
    with pytest.raises(BenchError, match="FILE.sqlite"):
        run_bench([], executor="ray", llm="replay:x.jsonl", record="c.jsonl")
