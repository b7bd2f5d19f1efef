"""The Python code is built in one-way layers: no module imports a layer above its own, and
no group of modules imports itself round in a cycle.

Every ``import`` and ``from ... import`` of every module of ``python/fracnet`` and
``postprocess/`` is read with :mod:`ast` (those inside functions too: an import hidden in a
function is still a dependency).  The layers, lowest first (docs/architecture.md):

0. ``fracnet`` (the package itself), ``errors``, ``repo``, ``paper``, ``plugin``,
   ``lammps_log``, ``templates`` (the reports' words), ``progress``: no fracnet imports
1. ``materials``, ``run``
2. ``bonds``, ``decks``: LAMMPS command text
3. ``network``: the pore-network format and extraction
4. ``specimen``: the generator
5. ``analysis``: readers of LAMMPS output and the analysis pipeline
6. drivers: ``lab``, ``cases``, ``bench``, ``demo``, ``lattice_example``
7. ``hydrofrac`` (the hydraulic-fracture campaign runs the laboratory's decks)
8. ``cli`` and ``postprocess/``

A module may import a lower layer, or modules of its own unit (a subpackage such as
``fracnet.lab`` or a top-level module); two units of one layer do not import each other
(the laboratory does not import the cases).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

LAYERS: tuple[tuple[str, ...], ...] = (
    ("fracnet", "fracnet.errors", "fracnet.repo", "fracnet.paper", "fracnet.plugin",
     "fracnet.lammps_log", "fracnet.templates", "fracnet.progress"),
    ("fracnet.materials", "fracnet.run"),
    ("fracnet.bonds", "fracnet.decks"),
    ("fracnet.network",),
    ("fracnet.specimen",),
    ("fracnet.analysis",),
    ("fracnet.lab", "fracnet.cases", "fracnet.bench", "fracnet.demo", "fracnet.lattice_example"),
    ("fracnet.hydrofrac",),
    ("fracnet.cli", "postprocess"),
)  # fmt: skip


def unit(module: str) -> str:
    """The layer entry a module belongs to: the longest listed prefix."""
    best = None
    for layer in LAYERS:
        for name in layer:
            if (module == name or module.startswith(name + ".")) and (
                best is None or len(name) > len(best)
            ):
                best = name
    if best is None:
        raise AssertionError(f"{module}: in no layer of LAYERS (add it)")
    return best


def layer_of(module: str) -> int:
    name = unit(module)
    return next(k for k, layer in enumerate(LAYERS) if name in layer)


def modules() -> dict[str, Path]:
    found = {}
    for path in sorted((ROOT / "python" / "fracnet").rglob("*.py")):
        parts = path.relative_to(ROOT / "python").with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    for path in sorted((ROOT / "postprocess").glob("*.py")):
        found[f"postprocess.{path.stem}"] = path
    return found


def imports(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The fracnet modules ``module`` imports (``from pkg import name`` of a submodule
    counts as that submodule)."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "fracnet"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] != "fracnet":
                continue
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                out.add(sub if sub in known else source)
    out.discard(module)
    return out


GRAPH = {m: imports(m, p, modules()) for m, p in modules().items()}


def test_every_module_is_in_a_layer():
    for module in GRAPH:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_no_module_imports_a_layer_above_or_beside_its_own(module):
    mine, wrong = layer_of(module), []
    for target in sorted(GRAPH[module]):
        theirs = layer_of(target)
        if theirs > mine or (theirs == mine and unit(target) != unit(module)):
            wrong.append(f"{target} (layer {theirs}, {unit(target)})")
    assert not wrong, f"{module} (layer {mine}, {unit(module)}) imports " + ", ".join(wrong)


def test_no_import_cycles():
    """Tarjan's strongly connected components of the module graph: all of size one."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in GRAPH.get(v, ()):
            if w not in GRAPH:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                cycles.append(sorted(group))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_the_checks_see_a_hidden_upward_import(tmp_path):
    """The reader finds an import inside a function, relative or absolute (the lab's old
    ``from fracnet.cases.setup import fluid_options`` and report <-> validate)."""
    f = tmp_path / "mod.py"
    f.write_text(
        "def f():\n    from fracnet.cases.setup import fluid_options\n"
        "    from ..lab import validate\n    from . import plots\n"
    )
    known = {"fracnet.cases.setup": f, "fracnet.lab.validate": f, "fracnet.lab.plots": f}
    found = imports("fracnet.lab.report", f, known)
    assert found == {"fracnet.cases.setup", "fracnet.lab.validate", "fracnet.lab.plots"}
    assert layer_of("fracnet.cases.setup") == layer_of("fracnet.lab.report")
    assert unit("fracnet.cases.setup") != unit("fracnet.lab.report")  # beside: refused
