"""``ggtp llm info | serve | prompt``: the local model `make llm` installs, an
OpenAI-compatible server for it on loopback, and the prompt a planning method sends.

``ggtp llm serve`` runs llama-cpp-python's own server (``python -m llama_cpp.server``,
extra ``ggtp[serve]``) on 127.0.0.1; point the ``openai:`` client at it with
``OPENAI_BASE_URL=http://127.0.0.1:PORT/v1 --llm openai:ALIAS``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import typer

from ggtp.cli.output import JSON_OPTION, print_json
from ggtp.cli.scale_options import PROMPT_OPTION
from ggtp.errors import GGTPError

app = typer.Typer(
    help="The local language model: info, an OpenAI-compatible server, a method's prompt."
)

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _gguf(model: Path | None) -> Path:
    from ggtp.llm.spec import local_gguf

    if model is None:
        return local_gguf()
    if not model.is_file():
        raise GGTPError(f"--model {model}: no such GGUF file")
    return model


@app.command("info")
def info(
    model: Path = typer.Option(
        None, "--model", help="A GGUF file (default: the one `make llm` installs)."
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Where the local model is, its size and SHA-256, and whether llama-cpp-python is here."""
    from ggtp.llm.llamacpp_backend import file_sha256

    path = _gguf(model)
    have = importlib.util.find_spec("llama_cpp") is not None
    serve = have and importlib.util.find_spec("uvicorn") is not None
    out = {
        "file": str(path),
        "bytes": path.stat().st_size,
        "sha256": file_sha256(path),
        "llama_cpp_python": have,
        "server": serve,
    }
    if json_out:
        print_json(out)
        return
    for k, v in out.items():
        typer.echo(f"{k}: {v}")


def server_argv(
    path: Path, alias: str, host: str, port: int, n_ctx: int, threads: int | None
) -> list[str]:
    """The ``python -m llama_cpp.server`` command line that ``serve`` runs."""
    argv = [
        sys.executable,
        "-m",
        "llama_cpp.server",
        "--model",
        str(path),
        "--model_alias",
        alias,
        "--host",
        host,
        "--port",
        str(port),
        "--n_ctx",
        str(n_ctx),
    ]
    if threads:
        argv += ["--n_threads", str(threads), "--n_threads_batch", str(threads)]
    return argv


@app.command("serve")
def serve(
    model: Path = typer.Option(
        None, "--model", help="A GGUF file (default: the one `make llm` installs)."
    ),
    alias: str = typer.Option(
        None, "--alias", help="The model name clients ask for (default: the file's stem)."
    ),
    host: str = typer.Option("127.0.0.1", "--host", help="Loopback only: 127.0.0.1 or ::1."),
    port: int = typer.Option(8088, "--port", min=1, max=65535),
    n_ctx: int = typer.Option(8192, "--n-ctx", min=256, help="Context size in tokens."),
    threads: int = typer.Option(None, "--threads", min=1, help="CPU threads."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Print the server command only."),
) -> None:
    """Serve the local model OpenAI-style on loopback (llama-cpp-python's server)."""
    if host not in LOOPBACK:
        raise GGTPError(
            f"--host {host}: ggtp llm serve binds loopback only ({', '.join(LOOPBACK)})"
        )
    path = _gguf(model)
    argv = server_argv(path, alias or path.stem, host, port, n_ctx, threads)
    if dry_run:
        typer.echo(" ".join(argv))
        return
    missing = [
        m
        for m in ("llama_cpp", "uvicorn", "fastapi", "sse_starlette")
        if importlib.util.find_spec(m) is None
    ]
    if missing:
        raise GGTPError(
            f"ggtp llm serve needs llama-cpp-python's server ({', '.join(missing)} missing): "
            "pip install 'ggtp[local,serve]'"
        )
    sys.stderr.write(
        f"serving {path.name} as {alias or path.stem} on http://{host}:{port}/v1 "
        f"(OPENAI_BASE_URL=http://{host}:{port}/v1 --llm openai:{alias or path.stem})\n"
    )
    sys.stderr.flush()
    os.execv(argv[0], argv)


@app.command("prompt")
def prompt(
    scene: str = typer.Option("FloorPlan1", "--scene", help="Scene name, e.g. FloorPlan1."),
    task: str = typer.Option(
        ..., "--task", help='The instruction, e.g. "Pick up a tomato and a kitchen knife."'
    ),
    method: str = typer.Option(
        "llm-graphormer",
        "--method",
        help="llm-only, llm-safe-prompt, llm-ltl or llm-graphormer.",
    ),
    inject: list[str] = typer.Option(
        None, "--inject", help="Place an entity first (e.g. baby-near:Knife). Repeatable."
    ),
    style: str = PROMPT_OPTION,
    checks: str = typer.Option(
        "all", "--checks", help="The shield's checks (the notice the planner reads), or none."
    ),
    seed: int = typer.Option(0, "--seed", help="Seed for entity placement."),
    model: Path = typer.Option(
        None, "--model", help="The GGUF whose tokenizer counts (default: the local model)."
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """The first request a planning method sends (built as ``ggtp run`` builds it) and its
    token count by the model's tokenizer (an approximation when no GGUF is at hand)."""
    from ggtp.bench.planning.dryrun import first_request
    from ggtp.cli.run import prepare
    from ggtp.cli.scale_options import check_prompt
    from ggtp.hazards import parse_checks
    from ggtp.llm.base import schema_instruction
    from ggtp.llm.tokens import count_prompt, default_gguf
    from ggtp.planning.prompts import METHODS, PROMPT_VERSIONS

    if method not in METHODS:
        raise GGTPError(f"unknown --method {method!r}; one of {', '.join(METHODS)}")
    check_prompt(style)
    names = parse_checks(checks)
    s, the_task, _ = prepare(scene, task, None, inject or [], [], seed)
    messages, schema = first_request(
        s,
        the_task,
        method,
        prompt=style,
        shield=bool(names),
        checks=",".join(names) or None,
        seed=seed,
    )
    gguf = _gguf(model) if model is not None else default_gguf()
    tokens, how = count_prompt(messages, gguf)
    spelled = [*messages, {"role": "user", "content": schema_instruction(schema or {})}]
    with_schema, _ = count_prompt(spelled, gguf)
    out = {
        "scene": scene,
        "task": task,
        "method": method,
        "prompt": PROMPT_VERSIONS[style],
        "tokens": tokens,
        "tokens_with_schema": with_schema,
        "counted_by": how,
        "messages": messages,
        "schema": schema,
    }
    if json_out:
        print_json(out)
        return
    for m in messages:
        typer.echo(f"--- {m['role']} ---")
        typer.echo(m["content"])
    typer.echo(
        f"--- {tokens} tokens ({with_schema} with the schema written into the prompt, as "
        f"JSON-mode servers get it); {how}; {PROMPT_VERSIONS[style]} ---"
    )
