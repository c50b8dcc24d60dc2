"""What a user gets from a fresh interpreter: light imports and ids reachable with the module prefix."""

import importlib.metadata
import subprocess
import sys
from pathlib import Path

import pytest

from gear_env.registry import VERSIONS

ROOT = Path(__file__).resolve().parents[1]
IDS = tuple(VERSIONS)


def _run(code: str) -> str:
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_import_gear_env_is_light():
    # (numba itself imports scipy when it is installed, so scipy is not on this list.)
    heavy = ("torch", "stable_baselines3", "control", "matplotlib.pyplot", "agents", "baselines")
    out = _run(f"import sys, gear_env; print([m for m in {heavy!r} if m in sys.modules])")
    assert out.strip() == "[]"


@pytest.mark.parametrize("env_id", IDS)
def test_make_with_module_prefix_in_a_fresh_interpreter(env_id):
    # No prior import: Gymnasium imports gear_env, which registers the ids.
    out = _run(
        "import gymnasium as gym\n"
        f"env = gym.make('gear_env:{env_id}')\n"
        "obs, info = env.reset(seed=0)\n"
        "print(env.observation_space.contains(obs), env.spec.max_episode_steps)"
    )
    contained, steps = out.split()
    assert contained == "True" and int(steps) > 0


def test_the_rl_extra_brings_what_training_imports():
    # agents.train validates and scores on the benchmark (scipy, python-control): "rl" alone must be enough.
    rl = [r.split(";")[0].strip() for r in importlib.metadata.requires("gear_env") if 'extra == "rl"' in r]
    assert "gear_env[control]" in rl, rl
