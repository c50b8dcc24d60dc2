"""The README's set-up commands are what CI runs, and its headline rows are the committed results: neither can rot
unnoticed.

A set-up command is the ``bash`` block right after a ``<!-- ci: main -->`` or ``<!-- ci: tests -->`` marker (the
README may have other bash blocks); the headline rows are the block between the markers of
:mod:`baselines.benchmark.headline`.
"""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
INSTALL = '.venv/bin/pip install -e ".[all]"'
TEST = ".venv/bin/python -m pytest -q -n auto --dist loadfile"


def _readme_commands() -> dict[str, list[str]]:
    marked = re.findall(r"<!-- ci: (\w+) -->\s*```bash\n(.*?)\n```", (ROOT / "README.md").read_text(), flags=re.S)
    commands: dict[str, list[str]] = {}
    for name, command in marked:
        commands.setdefault(name, []).append(command)
    return commands


def test_readme_has_the_two_set_up_commands():
    commands = _readme_commands()
    assert sorted(commands) == ["main", "tests"]
    assert len(commands["main"]) == len(commands["tests"]) == 1
    (main,), (tests,) = commands["main"], commands["tests"]
    assert INSTALL in main and INSTALL in tests
    assert tests.endswith(TEST)
    assert "torch==2.13.0" in main and "torch==2.13.0" in tests


def test_ci_runs_the_readme_commands():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "python3 -m venv .venv" in ci
    assert ".venv/bin/pip install --quiet torch==2.13.0" in ci
    assert INSTALL.replace("pip install", "pip install --quiet") in ci
    assert TEST in ci
    assert "mkdocs build --strict" in ci


def test_readme_headline_rows_are_generated_from_the_committed_results(tmp_path):
    from baselines.benchmark import headline

    text = (ROOT / "README.md").read_text()
    assert headline.readme_block(text) == headline.generated(), "run: python -m baselines.benchmark.headline --write"
    # --write puts the generated rows back into a README whose block went stale, and the check then passes.
    stale = tmp_path / "README.md"
    stale.write_text(text.replace("| 2.386 W (", "| 2.999 W ("))
    assert headline.main(["--readme", str(stale)]) == 1
    assert headline.main(["--readme", str(stale), "--write"]) == 0
    assert stale.read_text() == text and headline.main(["--readme", str(stale)]) == 0
    # A block whose markers are missing or out of order is refused, not guessed at.
    swapped = text.replace(headline.START, "@@").replace(headline.END, headline.START).replace("@@", headline.END)
    with pytest.raises(ValueError, match="one line"):
        headline.readme_block(swapped)
