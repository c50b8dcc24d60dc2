"""The README's two commands are what CI runs, so they cannot rot unnoticed."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INSTALL = '.venv/bin/pip install -e ".[all]"'
TEST = ".venv/bin/python -m pytest -q"


def _readme_commands():
    return re.findall(r"```bash\n(.*?)\n```", (ROOT / "README.md").read_text(), flags=re.S)


def test_readme_has_exactly_two_commands():
    commands = _readme_commands()
    assert len(commands) == 2
    main, tests = commands
    assert INSTALL in main and INSTALL in tests
    assert tests.endswith(TEST)
    assert "torch==2.13.0" in main and "torch==2.13.0" in tests


def test_ci_runs_the_readme_commands():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "python3 -m venv .venv" in ci
    assert ".venv/bin/pip install --quiet torch==2.13.0" in ci
    assert INSTALL.replace("pip install", "pip install --quiet") in ci
    assert TEST in ci
