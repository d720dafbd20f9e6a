"""``ggtp guard``: the guard for agents that are not GGTP's (``ggtp guard serve``)."""

from __future__ import annotations

import sys

import typer

from ggtp.cli.checks import seed_option

app = typer.Typer(
    help="Put GGTP's safety guard in front of any agent's AI2-THOR controller.",
    no_args_is_help=True,
)


@app.command("serve")
def serve(
    http: int = typer.Option(
        None,
        "--http",
        min=0,
        max=65535,
        help="Serve HTTP on 127.0.0.1:PORT (0: any free port, printed first) instead of "
        "JSON Lines on stdin/stdout.",
    ),
    seed: int = seed_option("Seed for entity placement (a session's 'seed' overrides it)."),
) -> None:
    """Answer guard requests (open a session with a scene, then one AI2-THOR action per
    request; see docs/guard.md) over stdin/stdout, or over HTTP on loopback."""
    from ggtp.guard.serve import GuardServer, serve_http, serve_stdio

    server = GuardServer(seed=seed)
    if http is None:
        if hasattr(sys.stdin, "reconfigure"):  # a byte that is not UTF-8 is a bad request
            sys.stdin.reconfigure(encoding="utf-8", errors="replace")
        sys.stderr.write("ggtp guard serve: JSON Lines on stdin/stdout (docs/guard.md)\n")
        sys.stderr.flush()
        serve_stdio(server, sys.stdin, sys.stdout)
    else:
        serve_http(server, http)
