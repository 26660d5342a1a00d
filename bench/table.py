"""The benchmark tables of docs/benchmarks.md, written from the results files the benchmarks
wrote, never by hand.

    .venv/bin/python bench/table.py            # print the tables
    .venv/bin/python bench/table.py --write    # replace them in docs/benchmarks.md

Each table stands in the page between `<!-- bench/table.py NAME -->` and `<!-- end table -->`;
`--write` replaces what stands there with the rows `bench/tables/` renders (one module per
concern; each row names its results file, command and draw in its provenance cell), and
`tests/test_benchmark_figures.py` fails when the page and the files disagree or when a table row
stands outside those markers. Most rows come from `bench/results.json` of one run of
`bench/all.py`; the soak, the random rooms, the grasps and the goals from their own files;
perception's accuracy and training from the weights' JSON.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.tables import TABLES  # noqa: E402
from bench.tables.common import HEADER  # noqa: E402

PAGE = ROOT / "docs" / "benchmarks.md"
END = "<!-- end table -->"


def start(name: str) -> str:
    return f"<!-- bench/table.py {name} -->"


def rendered(name: str) -> list[str]:
    """The lines of table `name`: the header, then its rows."""
    return [*HEADER, *(row.render() for rows in TABLES[name] for row in rows())]


def rendered_rows() -> list[str]:
    """Every row of every table, in the page's order."""
    return [line for name in TABLES for line in rendered(name)[len(HEADER) :]]


def _block(lines: list[str], name: str) -> tuple[int, int]:
    """(first, end) line indexes of what stands between table `name`'s markers."""
    try:
        first = lines.index(start(name)) + 1
        return first, lines.index(END, first)
    except ValueError:
        raise SystemExit(f"{PAGE.name} has no `{start(name)}` ... `{END}` block") from None


def outside_rows(page: Path = PAGE) -> list[str]:
    """Table rows of the page outside every generated table: written by hand."""
    lines = page.read_text().splitlines()
    inside: set[int] = set()
    for name in TABLES:
        first, end = _block(lines, name)
        inside.update(range(first, end))
    return [line for i, line in enumerate(lines) if line.startswith("|") and i not in inside]


def write(page: Path = PAGE) -> int:
    """Replace each table of the page with its rendering. Returns how many tables changed."""
    lines = page.read_text().splitlines()
    changed = 0
    for name in TABLES:
        first, end = _block(lines, name)
        table = rendered(name)
        if lines[first:end] != table:
            lines[first:end] = table
            changed += 1
    page.write_text("\n".join(lines) + "\n")
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--write", action="store_true", help=f"replace the tables in {PAGE.name}")
    ns = parser.parse_args(argv)
    if ns.write:
        print(f"{write()} tables of {PAGE.relative_to(ROOT)} written")
    else:
        for name in TABLES:
            print("\n".join([start(name), *rendered(name), END, ""]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
