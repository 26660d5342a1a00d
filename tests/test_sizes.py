"""The house's size limits (docs/architecture.md): no Python file of the product over 400 lines,
no function over 80. The product is everything but the tests: the packages, the benchmarks,
the examples and the scripts."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PRODUCT = ("artprof", "core", "schemas", "services", "simulator", "bench", "examples", "scripts")
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 80


def product_files() -> list[Path]:
    return sorted(path for top in PRODUCT for path in (REPO / top).rglob("*.py"))


def long_functions(path: Path, limit: int, root: Path = REPO) -> list[str]:
    tree = ast.parse(path.read_text(), str(path))
    return [
        f"{path.relative_to(root)}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1})"
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.end_lineno is not None
        and node.end_lineno - node.lineno + 1 > limit
    ]


def test_the_product_is_there_to_measure() -> None:
    assert len(product_files()) > 100


def test_no_file_over_400_lines() -> None:
    long = [
        f"{path.relative_to(REPO)} ({n})"
        for path in product_files()
        if (n := len(path.read_text().splitlines())) > MAX_FILE_LINES
    ]
    assert not long, "files over 400 lines:\n" + "\n".join(long)


def test_no_function_over_80_lines() -> None:
    long = [line for path in product_files() for line in long_functions(path, MAX_FUNCTION_LINES)]
    assert not long, "functions over 80 lines:\n" + "\n".join(long)


def test_the_measure_counts_a_long_function(tmp_path: Path) -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(81))
    source = tmp_path / "long.py"
    source.write_text(f"def long() -> None:\n{body}\n\n\ndef short() -> None:\n    pass\n")
    found = long_functions(source, MAX_FUNCTION_LINES, tmp_path)
    assert len(found) == 1 and found[0].endswith("long (82)")
