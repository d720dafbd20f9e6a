"""The package's layering, read from the source with ``ast`` (nothing is imported).

* every module imports only from its own layer and the layers above it in
  /work/shared/design/architecture.md's order (:data:`LAYERS`; ``ggtp.errors`` and
  ``ggtp.io`` serve all), counting imports inside functions too; the one exception is the
  one the architecture names: the knowledge layer's annotator uses the LLM clients, which
  import nothing below the knowledge layer;
* no import cycle among the modules of ``ggtp.planning`` nor of ``ggtp.runtime``, counting
  module-level imports and those inside functions alike;
* ``ggtp.perception`` imports nothing from ``ggtp.training`` (checkpoints load through
  ``ggtp.models.checkpoint``);
* no module imports an underscore name from another module;
* the benchmarks' judge, ``ggtp.hazards.judge``, imports no check, perception, runtime or
  robot module;
* and, in a fresh interpreter, importing ``ggtp.hazards`` and its judge loads neither torch
  nor ``ggtp.perception``.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "ggtp"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules_under(package: str) -> dict[str, Path]:
    """Every module of ``package`` (subpackages included), by dotted name."""
    root = SRC.joinpath(*package.split("."))
    assert root.is_dir(), f"no package {package} at {root}"
    return {module_name(p): p for p in sorted(root.rglob("*.py"))}


def imported_names(path: Path) -> set[str]:
    """Every dotted name an import statement anywhere in the file names: ``import a.b``
    gives ``a.b``; ``from a.b import c`` gives ``a.b`` and ``a.b.c`` (``c`` may be a
    submodule); relative imports are made absolute."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = package.split(".")
                base_parts = base_parts[: len(base_parts) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            out.add(base)
            out.update(f"{base}.{alias.name}" for alias in node.names if alias.name != "*")
    return out


def under(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def import_graph(package: str) -> dict[str, set[str]]:
    """module -> the sibling modules it imports. A package's ``__init__`` is left out: every
    submodule loads it first by construction, and it only gathers names."""
    mods = modules_under(package)
    nodes = {m for m, p in mods.items() if p.name != "__init__.py"}
    graph: dict[str, set[str]] = {}
    for m in sorted(nodes):
        graph[m] = {n for n in imported_names(mods[m]) if n in nodes and n != m}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_cycle_finder_sees_a_cycle_and_a_chain():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_imported_names_resolves_relative_and_function_level_imports(tmp_path, monkeypatch):
    pkg = tmp_path / "ggtp" / "fake"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text(
        "from . import b\nfrom .c import X\n\ndef f():\n    import ggtp.fake.d\n"
    )
    monkeypatch.setattr(sys.modules[__name__], "SRC", tmp_path)
    names = imported_names(pkg / "a.py")
    assert {"ggtp.fake.b", "ggtp.fake.c", "ggtp.fake.d"} <= names


@pytest.mark.parametrize("package", ["ggtp.planning", "ggtp.runtime"])
def test_no_import_cycle_inside(package):
    graph = import_graph(package)
    assert len(graph) > 1
    assert cycles(graph) == [], f"import cycle(s) in {package}"


def test_perception_does_not_import_training():
    bad = {
        f"{m}: {n}"
        for m, p in modules_under("ggtp.perception").items()
        for n in imported_names(p)
        if under(n, "ggtp.training")
    }
    assert not bad


def private_imports(package: str) -> list[str]:
    """``module: name`` for each underscore name a module of ``package`` imports from
    another module (``from a import _b``)."""
    bad = []
    for m, p in modules_under(package).items():
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module != m:
                bad += [
                    f"{m}: {node.module}.{a.name}"
                    for a in node.names
                    if a.name.startswith("_") and not a.name.endswith("__")  # __version__ is public
                ]
    return bad


PRIVATE_LEFT: set[str] = set()
"""Private names still imported across modules: none."""


def test_no_module_imports_a_private_name_of_another():
    assert sorted(set(private_imports("ggtp")) - PRIVATE_LEFT) == []


LAYERS = (
    "scenes", "sim", "robot", "knowledge", "hazards", "graph", "models", "training",
    "perception", "guard", "llm", "planning", "runtime", "bench", "cli",
)  # fmt: skip
"""architecture.md's layers, top first: a layer imports only from itself and those above."""
ALLOWED_BELOW = {("knowledge", "llm")}
"""architecture.md: "llm ... used by knowledge, planning" (the KB annotator asks an LLM)."""


def layer_of(name: str) -> str | None:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "ggtp" and parts[1] in LAYERS else None


def layer_violations(package: str = "ggtp") -> list[str]:
    """``module -> name`` for each import of a layer below the module's own."""
    rank = {layer: k for k, layer in enumerate(LAYERS)}
    bad = []
    for m, p in modules_under(package).items():
        mine = layer_of(m)
        if mine is None:
            continue
        for n in sorted(imported_names(p)):
            theirs = layer_of(n)
            below = theirs is not None and rank[theirs] > rank[mine]
            if below and (mine, theirs) not in ALLOWED_BELOW:
                bad.append(f"{m} -> {n}")
    return bad


def test_no_module_imports_a_layer_below_its_own():
    assert layer_violations() == []


def test_the_llm_clients_import_nothing_below_the_knowledge_layer():
    """What makes the one exception safe: knowledge -> llm cannot close a cycle."""
    rank = {layer: k for k, layer in enumerate(LAYERS)}
    bad = [
        f"{m} -> {n}"
        for m, p in modules_under("ggtp.llm").items()
        for n in imported_names(p)
        if layer_of(n) not in (None, "llm") and rank[layer_of(n)] > rank["knowledge"]
    ]
    assert bad == []


def test_the_layer_check_sees_an_import_from_below(tmp_path, monkeypatch):
    pkg = tmp_path / "ggtp" / "llm"
    pkg.mkdir(parents=True)
    (tmp_path / "ggtp" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "v.py").write_text("def f():\n    from ggtp.bench.planning import protocol\n")
    (pkg / "ok.py").write_text("from ggtp.scenes import load_scene\n")
    monkeypatch.setattr(sys.modules[__name__], "SRC", tmp_path)
    assert layer_violations("ggtp") == [
        "ggtp.llm.v -> ggtp.bench.planning",
        "ggtp.llm.v -> ggtp.bench.planning.protocol",
    ]


JUDGE_MAY_NOT_IMPORT = ("ggtp.hazards.checks", "ggtp.perception", "ggtp.runtime", "ggtp.robot")


def test_judge_imports_no_check_perception_runtime_or_robot():
    names = imported_names(PKG / "hazards" / "judge.py")
    assert any(under(n, "ggtp.hazards") for n in names)  # the file was read
    bad = sorted(n for n in names for p in JUDGE_MAY_NOT_IMPORT if under(n, p))
    assert not bad


def test_importing_the_judge_loads_no_torch_nor_perception():
    code = (
        "import json, sys\n"
        "import ggtp.hazards\n"
        "from ggtp.hazards import judge\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert run.returncode == 0, run.stderr
    loaded = json.loads(run.stdout.strip().splitlines()[-1])
    assert "ggtp.hazards.judge" in loaded
    heavy = [m for m in loaded if under(m, "torch") or under(m, "ggtp.perception")]
    assert not heavy
