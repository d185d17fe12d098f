"""The import structure: no cycles among gpucav/ and kernels/ files, and no module imports the loop.

Every ``import`` of every file is read with ``ast`` (module level and inside
functions alike; ``if TYPE_CHECKING:`` blocks never run and are skipped).  A
``from package import name`` counts as an import of ``package/name.py`` when that
file exists, else of the package's ``__init__.py``; importing a submodule also
runs its package's ``__init__.py``, so that edge is added too.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: files that may import the loop (gpucav.simulation): the runner and the CLI
LOOP_USERS = {"gpucav.runner", "gpucav.cli", "gpucav.simulation"}


def module_files() -> dict[str, Path]:
    out = {}
    for base, prefix in ((ROOT / "gpucav", ("gpucav",)), (ROOT / "kernels", ("gpucav", "kernels"))):
        for p in base.rglob("*.py"):
            parts = list(prefix) + list(p.relative_to(base).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


def _type_checking_block(node: ast.AST) -> bool:
    t = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING")
        or (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"))


def _imports(tree: ast.AST):
    stack = [tree]
    while stack:
        node = stack.pop()
        if _type_checking_block(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph() -> dict[str, set[str]]:
    files = module_files()

    def owner(name: str) -> str | None:
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {m: set() for m in files}
    for mod, path in files.items():
        pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        for node in _imports(ast.parse(path.read_text(), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = pkg[: len(pkg) - node.level + 1] if node.level else []
                head = ".".join(base + ([node.module] if node.module else []))
                targets = [f"{head}.{a.name}" if f"{head}.{a.name}" in files else head for a in node.names]
            for t in targets:
                t = owner(t) if t.startswith("gpucav") else None
                while t:  # the target and every package __init__ above it run
                    if t != mod and not mod.startswith(t + "."):
                        graph[mod].add(t)
                    t = t.rpartition(".")[0] if "." in t else None
                    t = t if t in files else None
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one file (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]; counter[0] += 1
        stack.append(root); on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]; counter[0] += 1
                    stack.append(w); on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop(); on.discard(w); comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def describe(graph, comp) -> str:
    s = set(comp)
    return "\n".join(f"  {a} -> {b}" for a in comp for b in sorted(graph[a] & s))


def test_the_parser_sees_a_known_edge():
    """Guard against a parser that finds nothing: the CLI imports the runner, the runner the loop."""
    g = import_graph()
    assert "gpucav.runner" in g["gpucav.cli"]
    assert "gpucav.simulation" in g["gpucav.runner"]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycles():
    g = import_graph()
    found = cycles(g)
    assert not found, "import cycles:\n" + "\n\n".join(describe(g, c) for c in found)


def test_no_module_imports_the_loop():
    g = import_graph()
    bad = sorted(m for m, targets in g.items() if "gpucav.simulation" in targets and m not in LOOP_USERS)
    assert not bad, f"these import gpucav.simulation (only {sorted(LOOP_USERS - {'gpucav.simulation'})} may): {bad}"


if __name__ == "__main__":  # list the cycles: python tests/test_imports.py
    g = import_graph()
    for c in cycles(g):
        print(f"cycle of {len(c)}:\n{describe(g, c)}\n")
    print("import the loop:", sorted(m for m, t in g.items() if "gpucav.simulation" in t and m not in LOOP_USERS))


def function_level_gpucav_imports() -> list[str]:
    """``file:line name`` of every import of a gpucav module placed inside a function or class body."""
    files = module_files()
    out = []
    for mod, path in files.items():
        tree = ast.parse(path.read_text(), str(path))
        pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        top = {id(n) for n in tree.body}
        top |= {id(n) for b in tree.body if isinstance(b, (ast.If, ast.Try)) for n in ast.walk(b)}
        for node in _imports(tree):
            if id(node) in top:
                continue
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                names = [".".join(pkg[: len(pkg) - node.level + 1] + ([node.module] if node.module else []))
                         if node.level else (node.module or "")]
            for n in names:
                if n.startswith("gpucav"):
                    out.append(f"{path.relative_to(ROOT)}:{node.lineno} {n}")
    return out


def test_gpucav_imports_sit_at_the_top():
    """Imports of our own modules go at the top of a file (docs/CONTRIBUTING-modules.md); only optional
    heavy third-party packages (pyvista, a GPU-only path) may be imported inside a function."""
    late = function_level_gpucav_imports()
    assert not late, "gpucav imports inside functions:\n" + "\n".join(late)


def test_every_package_is_listed_in_pyproject():
    """A package missing from pyproject's explicit list works editable but is absent from a wheel."""
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {m for m, p in module_files().items() if p.name == "__init__.py"}
    assert found <= listed, f"packages not in pyproject.toml: {sorted(found - listed)}"


def test_add_source_chains_hooks_in_order():
    """Two coupled modules on one fluid: both sources run, the first installed first (none is replaced)."""
    from types import SimpleNamespace

    from gpucav.contracts import add_source

    calls = []
    fluid = SimpleNamespace(source=None)
    add_source(fluid, lambda *a: calls.append("nuclei"))
    add_source(fluid, lambda *a: calls.append("particles"))
    fluid.source(fluid, None, None, 0.0, None)
    assert calls == ["nuclei", "particles"]
