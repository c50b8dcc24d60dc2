"""The in-service agents page's tables are what ``python -m agents.summary`` makes of the committed evaluations."""

import json
import shlex
from pathlib import Path

import pytest

from agents import summary

ROOT = Path(__file__).resolve().parents[1]
TABLES = sorted((ROOT / "docs" / "results" / "agents").glob("in_service*.md"))


def test_the_page_includes_each_generated_table():
    page = (ROOT / "docs" / "agents" / "in-service.md").read_text()
    assert [t.name for t in TABLES] == ["in_service.md", "in_service_shared_streams.md"]
    for table in TABLES:
        assert f'--8<-- "results/agents/{table.name}"' in page


@pytest.mark.parametrize("table", TABLES, ids=lambda path: path.name)
def test_committed_tables_regenerate_from_their_command(table, tmp_path, monkeypatch):
    first = table.read_text().splitlines()[0]
    command = shlex.split(first.split("`")[1])
    assert command[:3] == ["python", "-m", "agents.summary"]
    arguments = command[3:]
    out = arguments.index("--out")
    arguments[out + 1] = str(tmp_path / table.name)
    monkeypatch.chdir(ROOT)
    assert summary.main(arguments) == 0
    regenerated = (tmp_path / table.name).read_text().splitlines()
    assert regenerated[1:] == table.read_text().splitlines()[1:], "rerun the command on the table's first line"


def test_rows_are_the_recorded_figures_and_bad_input_is_named(tmp_path):
    record = json.loads((ROOT / "docs/results/agents/DropTest-v1_sac/evaluation.json").read_text())
    text = summary.summary_table([("sac", record)])
    (entry,) = [e for e in record["suites"] if e["suite"] == "in_service_monte_carlo"]
    assert f"{entry['iqm_normalized_score']:.2f} [{entry['iqm_ci_low']:.2f}, {entry['iqm_ci_high']:.2f}]" in text
    assert text.splitlines()[2].startswith("| sac | 0, 1, 2, 3, 4 | 3 (`median_final_return`) |")
    with pytest.raises(ValueError, match="has no suite 'nominal'"):
        summary.summary_table([("sac", record)], suite="nominal")
    other = dict(record, figure="peak_actuator_force")
    with pytest.raises(ValueError, match="one figure"):
        summary.summary_table([("sac", record), ("other", other)])
    with pytest.raises(SystemExit):
        summary.main([str(tmp_path)])  # no evaluation.json there


def test_labels_split_at_the_first_equals_sign_as_the_evaluate_commands(tmp_path, monkeypatch):
    from agents.evaluate import _source

    monkeypatch.chdir(tmp_path)
    assert summary._labelled("SAC=runs/sweep/learning_rate=1e-4") == ("SAC", Path("runs/sweep/learning_rate=1e-4"))
    assert summary._labelled("runs/sweep/default") == ("default", Path("runs/sweep/default"))
    combination = tmp_path / "learning_rate=1e-4"  # an existing path is a path, '=' and all
    combination.mkdir()
    assert summary._labelled("learning_rate=1e-4") == ("learning_rate=1e-4", Path("learning_rate=1e-4"))
    assert _source("learning_rate=1e-4") == "learning_rate=1e-4"
    assert _source("SAC=runs/sweep/learning_rate=1e-4") == ("SAC", "runs/sweep/learning_rate=1e-4")
