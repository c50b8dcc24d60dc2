"""The speed benchmark runs and writes its numbers; it asserts no timings (those vary by machine)."""

import json

from gear_env import speed


def test_speed_benchmark_writes_its_figures(tmp_path, capsys):
    out = tmp_path / "speed.json"
    results = speed.main(["--batch", "8", "--no-envs", "--out", str(out)])
    written = json.loads(out.read_text())
    assert written == json.loads(json.dumps(results))
    drop = written["drop_test"]
    assert drop["batch_size"] == 8
    for key in ("single_drop_test_s", "solve_ivp_rk45_rtol1e-6_s", "core_batch_per_drop_s"):
        assert drop[key] > 0.0
    assert "single_drop_test_s" in capsys.readouterr().out
