"""The README is the two-minute page: short, its two commands at the top (the second exactly what
CI runs), its layout naming every package, its links pointing at pages that exist, and the key
table it sends readers to (docs/keys.md) naming every key of `schemas/`."""

from __future__ import annotations

import re
import shlex

from tests.helpers.deploy import REPO

README = REPO / "README.md"
INSTALL_AND_RUN = "bash scripts/setup.sh && .venv/bin/artprof run --scene 4 --record scene4.rrd"
TEST = "bash scripts/test.sh"


def readme() -> list[str]:
    return README.read_text().splitlines()


def test_the_readme_reads_in_two_minutes() -> None:
    lines = readme()
    assert len(lines) <= 120
    wide = [line for line in lines if len(line) > 120 and not line.startswith("|")]
    assert wide == []


def test_the_two_commands_stand_in_the_first_code_block() -> None:
    lines = readme()
    first = lines.index("```bash")
    block = lines[first + 1 : lines.index("```", first + 1)]
    commands = [line for line in block if line and not line.startswith("#")]
    assert commands == [INSTALL_AND_RUN, TEST]


def test_ci_runs_exactly_the_readme_test_command() -> None:
    steps = [
        line
        for line in (REPO / ".ci" / "run").read_text().splitlines()
        if line.strip() and not line.startswith("#") and not line.startswith(("set ", "cd "))
    ]
    assert len(steps) == 1
    assert shlex.split(steps[0]) == ["exec", *shlex.split(TEST)]


def test_every_doc_page_is_linked_and_every_link_exists() -> None:
    text = README.read_text()
    named = set(re.findall(r"\]\(([^)]+)\)", text)) | set(re.findall(r"`(docs/[\w.-]+\.md)`", text))
    missing = sorted(path for path in named if not (REPO / path).exists())
    assert missing == []
    pages = {f"docs/{page.name}" for page in (REPO / "docs").glob("*.md")}
    assert sorted(pages - named) == []


def test_the_layout_names_every_package() -> None:
    text = README.read_text()
    layout = text[text.index("## Layout") : text.index("## Documentation")]
    tops = {p.parent.name for p in REPO.glob("*/__init__.py")} - {"tests"}
    subs = {
        f"{top}/{p.parent.name}"
        for top in ("services", "artprof")
        for p in (REPO / top).glob("*/__init__.py")
    }
    unnamed = sorted(name for name in tops | subs if f"`{name}/" not in layout)
    assert unnamed == []


def schema_keys() -> set[str]:
    """Every key suffix a module of `schemas/` declares (`..._KEY: Final = "..."`)."""
    keys = set()
    for path in sorted((REPO / "schemas").glob("*.py")):
        keys |= set(re.findall(r'^[A-Z_]+_KEY: Final = "([^"]+)"', path.read_text(), re.M))
    return keys


def test_the_key_table_names_every_key_of_the_schemas() -> None:
    table = {
        match.group(1)
        for line in (REPO / "docs" / "keys.md").read_text().splitlines()
        if (match := re.match(r"\| `artprof/([^`]+)` \|", line))
    }
    keys = schema_keys()
    assert len(keys) > 30
    assert sorted(keys - table) == []
