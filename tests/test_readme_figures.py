"""The README's benchmark rows that `bench/table.py` writes agree with the results files."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench import table


def test_every_generated_row_is_in_the_readme_as_the_results_file_says() -> None:
    readme = table.README.read_text().splitlines()
    missing = [row for row in table.rendered() if row not in readme]
    assert not missing, "run `python bench/table.py --write`; stale rows:\n" + "\n".join(missing)


def test_a_changed_figure_is_caught_and_written_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    readme = tmp_path / "README.md"
    rows = table.rendered()
    readme.write_text("# x\n\n| what | figure | target |\n|---|---|---|\n" + "\n".join(rows) + "\n")
    stale = readme.read_text().replace(rows[0], rows[0].replace(" ms |", " ms (edited) |", 1))
    readme.write_text(stale)
    assert rows[0] not in readme.read_text().splitlines()
    assert table.write(readme) == 1
    assert rows[0] in readme.read_text().splitlines()
