"""The import contract of the house (docs/architecture.md): the layers, bottom first, and no cycles.

Every `import` counts, wherever it stands: at module level, under `TYPE_CHECKING`, or inside a
function. `from a.b import c` is an import of the module `a.b.c` where that module exists, else
of `a.b` (the way import-linter's grimp reads it); importing a package's submodule does not count
as importing the package's `__init__` again.

A module may import its own layer's package and any lower layer, never a higher one, and never
a sibling package of its own layer. Across the whole tree (bench and examples included) no two
modules import each other, directly or around a longer loop.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# Bottom first; packages on one line are siblings, which must not import each other.
LAYERS: list[tuple[str, ...]] = [
    ("schemas",),
    ("core",),
    ("simulator",),
    ("services",),
    ("artprof.viewer",),
    ("artprof.evaluation", "artprof.system", "artprof.conformance"),
    ("artprof.cli",),
]
PRODUCT = ("schemas", "core", "simulator", "services", "artprof")
TREE = (*PRODUCT, "bench", "examples")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    found: dict[str, Path] = {}
    for top in TREE:
        for path in sorted((REPO / top).rglob("*.py")):
            found[module_name(path)] = path
    return found


def imports(name: str, path: Path, known: dict[str, Path]) -> Iterator[str]:
    """The project modules that `name` imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join([*anchor, base] if base else anchor)
            targets = [
                f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base
                for alias in node.names
            ]
        for written in targets:
            target = written
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: set(imports(name, path, known)) for name, path in known.items()}


def layer_of(name: str) -> tuple[int, str] | None:
    for index, layer in enumerate(LAYERS):
        for package in layer:
            if name == package or name.startswith(package + "."):
                return index, package
    return None


def test_every_product_module_has_a_layer() -> None:
    loose = [
        name
        for name in graph()
        if name.split(".")[0] in PRODUCT and name != "artprof" and layer_of(name) is None
    ]
    assert not loose, f"modules outside every layer: {loose}"


def test_no_module_imports_a_higher_layer_or_a_sibling() -> None:
    broken = []
    for name, targets in graph().items():
        mine = layer_of(name)
        if mine is None:
            continue
        for target in targets:
            theirs = layer_of(target)
            if theirs is None or theirs[1] == mine[1]:
                continue
            if theirs[0] >= mine[0]:
                broken.append(f"{name} -> {target}")
    assert not broken, "imports against the layers:\n" + "\n".join(sorted(broken))


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_two_modules_import_each_other() -> None:
    loops = cycles(graph())
    assert not loops, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in loops)


def test_the_contract_catches_what_it_forbids() -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
    core, cli = layer_of("core.errors"), layer_of("artprof.cli.app")
    assert core is not None and cli is not None and core[0] < cli[0]
    assert layer_of("artprof.system.runner") == (5, "artprof.system")
