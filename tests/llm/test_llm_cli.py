"""``ggtp llm info | serve`` without a model server running (no llama-cpp-python needed)."""

import pytest

from ggtp.cli.app import main


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    captured = capsys.readouterr()
    return exc.value.code, captured.out, captured.err


@pytest.fixture
def fake_gguf(tmp_path, monkeypatch):
    f = tmp_path / "tiny.gguf"
    f.write_bytes(b"GGUF" + b"\0" * 60)
    monkeypatch.setenv("GGTP_LOCAL_GGUF", str(f))
    return f


def test_serve_dry_run_is_llama_cpp_servers_command_on_loopback(fake_gguf, capsys):
    code, out, _ = _run(["llm", "serve", "--port", "8111", "--threads", "2", "--dry-run"], capsys)
    assert code in (0, None)
    assert "-m llama_cpp.server --model " + str(fake_gguf) in out
    assert "--host 127.0.0.1 --port 8111" in out and "--model_alias tiny" in out


def test_serve_refuses_a_public_interface(fake_gguf, capsys):
    code, _, err = _run(["llm", "serve", "--host", "0.0.0.0"], capsys)
    assert code == 2 and "loopback only" in err


def test_info_hashes_the_model(fake_gguf, capsys):
    import hashlib
    import json

    code, out, _ = _run(["llm", "info", "--json"], capsys)
    assert code in (0, None)
    assert json.loads(out)["sha256"] == hashlib.sha256(fake_gguf.read_bytes()).hexdigest()


def test_info_without_a_model_says_make_llm(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("GGTP_LOCAL_GGUF", str(tmp_path / "none.gguf"))
    code, _, err = _run(["llm", "info"], capsys)
    assert code == 2 and "is not a file" in err
