"""docs/benchmarks.md's tables are what `bench/table.py` writes from the results files.

Every table row of the page stands inside a generated table, and every generated table is in
the page as the results files say: no figure of the page is written by hand.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bench import table
from bench.tables import TABLES


def test_every_table_is_in_the_page_as_the_results_files_say() -> None:
    lines = table.PAGE.read_text().splitlines()
    stale = []
    for name in TABLES:
        first = lines.index(table.start(name)) + 1
        if lines[first : lines.index(table.END, first)] != table.rendered(name):
            stale.append(name)
    assert not stale, f"run `python bench/table.py --write`; stale tables: {stale}"


def test_no_table_row_of_the_page_is_written_by_hand() -> None:
    assert table.outside_rows() == []


def test_every_row_names_its_results_file() -> None:
    for row in table.rendered_rows():
        provenance = row.rstrip(" |").rsplit(" | ", 1)[1]
        assert provenance.startswith("`") and ".json`" in provenance, row


def _page(tmp_path: Path) -> Path:
    page = tmp_path / "benchmarks.md"
    page.write_text("# x\n\n" + "\n".join(f"{table.start(name)}\n{table.END}\n" for name in TABLES))
    assert table.write(page) == len(TABLES)
    return page


def test_a_changed_figure_is_caught_and_written_back(tmp_path: Path) -> None:
    page = _page(tmp_path)
    row = table.rendered_rows()[0]
    page.write_text(page.read_text().replace(row, row.replace(" ms |", " ms (edited) |", 1)))
    assert row not in page.read_text().splitlines()
    assert table.write(page) == 1
    assert row in page.read_text().splitlines()
    assert table.write(page) == 0


def test_a_hand_written_row_outside_the_tables_is_caught(tmp_path: Path) -> None:
    page = _page(tmp_path)
    page.write_text(page.read_text() + "\n| a figure | 1.0 ms | by hand |\n")
    assert table.outside_rows(page) == ["| a figure | 1.0 ms | by hand |"]


def test_a_page_without_a_table_marker_is_refused(tmp_path: Path) -> None:
    page = tmp_path / "benchmarks.md"
    page.write_text("# x\n")
    with pytest.raises(SystemExit, match=re.escape("no `<!-- bench/table.py")):
        table.write(page)
