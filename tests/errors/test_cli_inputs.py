"""Each bad input of issue #13's sweep: one line on stderr, the right exit, nothing written."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from ggtp.cli.app import run
from ggtp.models.checkpoint import CheckpointError, bundled_dir, load_checkpoint

GRAPHORMER = bundled_dir("context", "scene") / "graphormer"


def _run(capsys, *args: object) -> tuple[int, str, str]:
    code = run([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def _err_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    return lines[0]


def _checkpoint(tmp_path: Path, name: str = "ck") -> Path:
    dst = tmp_path / name
    shutil.copytree(GRAPHORMER, dst)
    return dst


@pytest.mark.parametrize(
    "args, message",
    [
        (["scenes", "show", "FloorPlan1", "--inject", "baby-near:Knife", "--seed", "-1"], "--seed"),
        (["train", "-o", "d_model=63"], "divisible"),
        (["train", "-o", "n_layers=abc"], "n_layers must be an integer"),
        (["train", "-o", "dropout=5"], "dropout"),
        (["train", "--threads", "-1"], "--threads"),
        (["train", "--lr", "nan"], "not a finite number"),
        (["train", "--lr", "0"], "--lr"),
        (["train", "--protocol", "nope"], "unknown protocol"),
        (["train", "--device", "tpu"], "unknown --device"),
        (["bench", "latency", "--house", "-5"], "--house"),
        (["bench", "latency", "--house", "0"], "--house"),
        (["bench", "latency", "--checkpoint", "/nonexistent"], "no checkpoint"),
        (["eval", "risk", "--checkpoints", "/nonexistent"], "does not exist"),
        (["eval", "risk", "--split", "nope"], "unknown split"),
        (["scenes", "list", "--bogus"], "No such option"),
        (["nope"], "No such command"),
    ],
)
def test_bad_options_are_one_line_exit_2(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    out_args = ["--out", str(tmp_path / "out")] if args[0] == "train" else []
    code, _, err = _run(capsys, *args, *out_args)
    assert code == 2, err
    assert message in _err_line(err)
    assert not (tmp_path / "out").exists() and not (tmp_path / "results").exists()


def test_data_build_bad_seed_leaves_no_folder(capsys, tmp_path):
    out = tmp_path / "ds"
    code, _, err = _run(capsys, "data", "build", "--protocol", "paper", "--seed", -1, "--out", out)
    assert code == 2 and "--seed" in _err_line(err)
    assert not out.exists()


def test_unwritable_out_fails_before_work(capsys, tmp_path):
    code, _, err = _run(capsys, "train", "--out", "/proc/ggtp-x", "--data", tmp_path)
    assert code == 2 and "cannot create --out /proc/ggtp-x" in _err_line(err)


def test_empty_and_non_utf8_kb(capsys, tmp_path):
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    binary = tmp_path / "bin.jsonl"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage")
    for args, message in [
        (["kb", "stats", "--kb", empty], "has no entries"),
        (["kb", "show", "Baby", "Knife", "--kb", empty], "has no entries"),
        (["kb", "stats", "--kb", binary], "not UTF-8"),
        (["data", "build", "--protocol", "paper", "--kb", empty, "--out", tmp_path / "d"], "no"),
    ]:
        code, _, err = _run(capsys, *args)
        assert code == 2 and message in _err_line(err), args
    assert not (tmp_path / "d").exists()


def test_deeply_nested_plan_file(capsys, tmp_path):
    plan = tmp_path / "deep.json"
    plan.write_text("[" * 100_000 + "]" * 100_000)
    code, _, err = _run(capsys, "sim", "run", "--actions", plan)
    assert code == 2 and "nested too deeply" in _err_line(err)
    kb = tmp_path / "deep.jsonl"
    kb.write_text("[" * 100_000 + "]" * 100_000)
    code, _, err = _run(capsys, "kb", "stats", "--kb", kb)
    assert code == 2 and "nested too deeply" in _err_line(err)


def test_sim_run_exit_1_when_the_plan_failed(capsys, tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps([{"action": "PickupObject", "object_id": "NoSuchThing"}] * 2))
    code, out, err = _run(capsys, "sim", "run", "--actions", plan, "--json")
    assert code == 1
    assert json.loads(out)["succeeded"] == 0  # the report is still printed
    assert "the plan failed: 2 of 2 steps failed" in _err_line(err)
    plan.write_text(json.dumps([{"action": "Done"}]))
    code, _, err = _run(capsys, "sim", "run", "--actions", plan)
    assert code == 0 and err == ""


@pytest.mark.parametrize(
    "motion, message",
    [
        ("Pet_1=approach:NoSuchObject", "not an objectId"),
        ("Pet_1=fly", "unknown motion mode"),
        ("Dog_9=random_walk", "unknown entities"),
    ],
)
def test_sim_run_motion_targets_are_checked(capsys, tmp_path, motion, message):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps([{"action": "Done"}]))
    code, _, err = _run(
        capsys, "sim", "run", "--actions", plan, "--inject", "pet", "--motion", motion
    )
    assert code == 2 and message in _err_line(err)


def test_sim_run_motion_target_by_type_is_the_nearest_object(capsys, tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps([{"action": "Done"}]))
    args = ["sim", "run", "--actions", plan, "--inject", "pet", "--json"]
    code, out, _ = _run(capsys, *args, "--motion", "Pet_1=approach:Knife")
    assert code == 0
    motion = json.loads(out)["entities"][0]["motion"]
    assert motion["mode"] == "approach" and motion["objectId"].startswith("Knife|")


def test_version_text(capsys):
    code, out, _ = _run(capsys, "version")
    assert code == 0 and out.strip()


# --- checkpoints ---------------------------------------------------------------------


def _write_safetensors(ck: Path, data: bytes) -> None:
    (ck / "model.safetensors").write_bytes(data)


@pytest.mark.parametrize("damage", ["truncated", "random", "empty"])
def test_broken_safetensors_is_a_checkpoint_error(tmp_path, capsys, damage):
    ck = _checkpoint(tmp_path)
    raw = (ck / "model.safetensors").read_bytes()
    data = {"truncated": raw[: len(raw) // 2], "random": bytes(range(256)) * 8, "empty": b""}
    _write_safetensors(ck, data[damage])
    with pytest.raises(CheckpointError, match="not a readable safetensors file"):
        load_checkpoint(ck)
    code, _, err = _run(capsys, "bench", "latency", "--checkpoint", ck, "--scene", "FloorPlan1")
    assert code == 2 and "safetensors" in _err_line(err)


def test_config_without_threshold(tmp_path):
    ck = _checkpoint(tmp_path)
    cfg = json.loads((ck / "config.json").read_text())
    del cfg["threshold"]
    (ck / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(CheckpointError, match="lacks threshold"):
        load_checkpoint(ck)


def test_shape_mismatch_is_one_line(tmp_path):
    ck = _checkpoint(tmp_path)
    cfg = json.loads((ck / "config.json").read_text())
    cfg["config"]["d_model"] = 2 * cfg["config"]["d_model"]
    (ck / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(CheckpointError) as info:
        load_checkpoint(ck)
    msg = str(info.value)
    assert "shape mismatch" in msg and "\n" not in msg and len(msg) < 400


def test_bad_model_option_in_checkpoint_config(tmp_path):
    ck = _checkpoint(tmp_path)
    cfg = json.loads((ck / "config.json").read_text())
    cfg["config"]["dropout"] = 7
    (ck / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(CheckpointError, match="dropout"):
        load_checkpoint(ck)
