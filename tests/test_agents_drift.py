"""``agents.drift`` finds the largest difference from the recorded figures, and names where it is."""

import math
from pathlib import Path

import pytest

from agents import drift


def test_differences_are_relative_largest_first_and_strict_at_zero():
    recorded = {"nominal": {"peak": 100.0, "rate": 0.0, "time": math.nan}, "far": {"peak": 50.0, "rate": 0.0}}
    now = {"nominal": {"peak": 100.5, "rate": 0.0, "time": math.nan}, "far": {"peak": 49.0, "rate": 0.0}}
    rows = drift.differences(now, recorded, ["nominal", "far"])
    largest = [(round(d, 12), suite, key) for d, suite, key, _, _ in rows[:2]]
    assert largest == [(0.02, "far", "peak"), (0.005, "nominal", "peak")]
    assert {row[0] for row in rows[2:]} == {0.0}  # equal zeros and two NaNs agree
    # A figure recorded as 0 that is not 0 now is infinitely far (no absolute tolerance), and a NaN on one side
    # only is the largest difference of all.
    now["far"]["rate"] = 1e-9
    assert drift.differences(now, recorded, ["far"])[0][:3] == (math.inf, "far", "rate")
    now["nominal"]["time"] = 3.0
    for order in (["nominal", "far"], ["far", "nominal"]):
        assert [row[1:3] for row in drift.differences(now, recorded, order)[:2]] == [
            ("nominal", "time"),
            ("far", "rate"),
        ]
    # Only the suites asked for count; a figure on one side only is refused.
    assert {row[1] for row in drift.differences(now, recorded, ["nominal"])} == {"nominal"}
    del now["far"]["rate"]
    with pytest.raises(KeyError, match="far: figures"):
        drift.differences(now, recorded, ["far"])


def test_rows_name_the_cpu_and_kernel_path(monkeypatch):
    for name in drift.KERNEL_PATH_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    assert drift.kernel_path() == "default"
    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")
    monkeypatch.setenv("NUMBA_CPU_NAME", "generic")
    assert drift.kernel_path() == "MKL_CBWR=COMPATIBLE NUMBA_CPU_NAME=generic"
    largest = (9.44e-5, "monte_carlo", "peak", 9635.99, 9636.9)
    row = drift.markdown_row("Retraction_td3", "AMD EPYC", drift.kernel_path(), largest)
    assert row == (
        "| `Retraction_td3` | AMD EPYC | `MKL_CBWR=COMPATIBLE NUMBA_CPU_NAME=generic` | 9.4e-05 | `monte_carlo` peak "
        "| 9635.99 | 9636.9 |\n"
    )
    assert drift.HEADER.splitlines()[0].count("|") == row.count("|")
    same = drift.markdown_row("DropTest_sac", "AMD EPYC", "default", (0.0, "nominal", "peak", 2.4, 2.4))
    assert same == "| `DropTest_sac` | AMD EPYC | `default` | 0 | every figure | | |\n"


def test_an_unknown_policy_is_a_usage_error(capsys):
    with pytest.raises(SystemExit):
        drift.main(["--policy", "DropTest_nope"])
    assert "not a shipped policy: DropTest_nope" in capsys.readouterr().err


def test_append_writes_the_header_once_and_a_row_per_policy_and_run(tmp_path, monkeypatch, capsys):
    pytest.importorskip("torch")
    import agents

    shipped = [Path("DropTest_sac"), Path("Retraction_td3")]
    monkeypatch.setattr(agents, "shipped_policies", lambda: shipped)
    found = {"DropTest_sac": (0.0, "nominal", "peak", 2.4, 2.4), "Retraction_td3": (2e-4, "monte_carlo", "peak", 1, 1)}
    monkeypatch.setattr(drift, "policy_differences", lambda source: [found[Path(source).name]])
    monkeypatch.delenv("MKL_CBWR", raising=False)
    table = tmp_path / "reproducibility" / "cpu.md"
    assert drift.main(["--append", str(table)]) == 0
    monkeypatch.setenv("MKL_CBWR", "AVX2")
    assert drift.main(["--policy", "Retraction_td3", "--append", str(table)]) == 0
    lines = table.read_text().splitlines()
    assert lines[:2] == drift.HEADER.splitlines() and len(lines) == 5
    assert "| `default` | 0 | every figure |" in lines[2] and "| `default` | 0.0002 |" in lines[3]
    assert lines[4].startswith("| `Retraction_td3` |") and "`MKL_CBWR=AVX2`" in lines[4]
    out = capsys.readouterr().out
    assert "DropTest_sac: largest relative difference 0 (every figure equal)" in out
    assert "Retraction_td3: largest relative difference 0.0002 (monte_carlo peak: 1, recorded 1)" in out
