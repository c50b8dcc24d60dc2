"""Record the v0 retraction and actuator figures that the in-service physics (MODEL.md section 9) must leave unchanged.

Run from the repository root, on the v0 code (before issue 17's physics landed)::

    .venv/bin/python tests/data/make_v0_retraction_reference.py

It writes ``tests/data/v0_retraction_reference.json``: for each case below, every metric, every series (or, for
an environment episode, the observation, reward and info columns) at the sample indices of the case, and a SHA-256
digest of every whole series (:func:`digest`, bit-identity), as JSON floats (Python's shortest round-trip repr, so
the file holds the float64 values exactly).  ``tests/test_retraction_v1.py`` recomputes the same cases with the
current code and compares them at 1e-12 relative on the CPU that recorded them, where any larger difference is a
change of v0's arithmetic (the classical controllers here are element-wise NumPy, no BLAS); on another CPU,
round-off differs and the figures are compared within the measured cross-CPU spread (``tests/tolerances.py``,
``docs/reproducibility.md``).  The digests are compared bit for bit on the CPU that recorded them, and on a CPU
whose own ``record_cpu_digests.py`` recorded.

The cases (:func:`cases`):

* :func:`gear_env.simulate.retraction` on :data:`gear_env.presets.F15_RETRACTION` in each mode (``actuator`` with
  full input: the retraction, then the up-lock stop held at the relief pressure; ``constant_velocity``; ``force``),
  a reversing servo signal that comes back onto the down-lock stop, the turbulent valve, and the steep climb-out
  (20° nose-up at 1.3 g, 100 m/s);
* ``Retraction-v0`` episodes (:class:`gear_env.envs.retraction.RetractionEnv`): the ``pid`` and ``lqr`` controllers
  of :mod:`baselines.retraction` on the nominal preset (seed 0), and ``pid`` on a randomized episode (the
  benchmark's Monte-Carlo ranges, seed 7);
* the stand-alone actuator (``Actuator-v0``'s physics): :func:`gear_env.simulate.actuator_test` of the paper's test
  for each of its three models, and an ``Actuator-v0`` episode under its ``pid`` (seed 0).
"""

import hashlib
import json
import math
import platform
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from gear_env import presets, simulate

OUT = Path(__file__).with_name("v0_retraction_reference.json")

#: Sample indices of the 10 ms retraction trajectories (1201 samples) and the 27 ms actuator test (931).
SAMPLES = (0, 1, 2, 5, 10, 25, 50, 100, 200, 300, 400, 500, 600, 630, 637, 640, 650, 700, 800, 1000, 1200)
CONSTANT_VELOCITY_SAMPLES = (0, 1, 10, 100, 200, 350, 500, 650, 699, 700)
ACTUATOR_SAMPLES = (0, 1, 5, 10, 50, 100, 200, 233, 300, 465, 600, 800, 930)
#: Episode steps sampled (clipped to the episode's length).
EPISODE_SAMPLES = (0, 1, 2, 5, 10, 20, 50, 100, 200, 300, 400, 500, 600, 650, 680, 700, 720, 1000, 1200)

_DEG = math.pi / 180.0
MONTE_CARLO_RANGES = {
    "pitch_attitude_range": (0.0, 20.0 * _DEG),
    "load_factor_range": (0.8, 1.5),
    "airspeed_range": (60.0, 100.0),
    "hinge_friction_scale_range": (0.5, 2.0),
    "supply_pressure_range": (2700.0 * 6894.757293168361, 3000.0 * 6894.757293168361),
}


def _reversing(t):
    """Full retraction input for 3 s, then reversing through the down-lock and back (deterministic)."""
    return 1.0 if t < 3.0 else float(np.clip(-1.2 * np.cos(0.9 * (t - 3.0)) + 0.1, -1.0, 1.0))


def _nose_high():
    config = presets.F15_RETRACTION
    return replace(config, loads=replace(config.loads, pitch_attitude=20.0 * _DEG, load_factor=1.3, airspeed=100.0))


def _turbulent():
    config = presets.F15_RETRACTION
    return replace(config, actuator=replace(config.actuator, model="turbulent"))


def retraction_cases():
    """``name -> (callable returning a Trajectory, sample indices)`` of :func:`gear_env.simulate.retraction`."""
    nominal = presets.F15_RETRACTION
    return {
        "actuator_full_input": (lambda: simulate.retraction(nominal, "actuator"), SAMPLES),
        "constant_velocity": (lambda: simulate.retraction(nominal, "constant_velocity"), CONSTANT_VELOCITY_SAMPLES),
        "force": (lambda: simulate.retraction(nominal, "force"), SAMPLES),
        "actuator_reversing": (lambda: simulate.retraction(nominal, "actuator", _reversing), SAMPLES),
        "actuator_turbulent": (lambda: simulate.retraction(_turbulent(), "actuator"), SAMPLES),
        "actuator_nose_high_100ms": (lambda: simulate.retraction(_nose_high(), "actuator"), SAMPLES),
    }


def actuator_cases():
    """``name -> (callable returning a Trajectory, sample indices)`` of the paper's actuator test."""
    test = presets.PAPER_ACTUATOR_TEST
    return {
        f"actuator_test_{model}": (lambda model=model: simulate.actuator_test(test, model), ACTUATOR_SAMPLES)
        for model in ("simple", "compressible", "turbulent")
    }


def episode_cases():
    """``name -> (env factory, controller name, reset seed)`` of the environment episodes."""
    from gear_env.envs.actuator import ActuatorEnv
    from gear_env.envs.retraction import RetractionEnv

    return {
        "Retraction-v0_pid_nominal": (lambda: RetractionEnv(), "Retraction", "pid", 0),
        "Retraction-v0_lqr_nominal": (lambda: RetractionEnv(), "Retraction", "lqr", 0),
        "Retraction-v0_pid_monte_carlo_seed7": (lambda: RetractionEnv(**MONTE_CARLO_RANGES), "Retraction", "pid", 7),
        "Actuator-v0_pid_nominal": (lambda: ActuatorEnv(), "Actuator", "pid", 0),
    }


def run_episode(make_env, env_name, controller_name, seed):
    """One episode of a single env under a classical controller designed on its nominal config.

    Returns ``(observations (steps + 1, obs_dim), rewards (steps,), actions (steps,), infos {key: (steps + 1,)},
    metrics)``; the episode ends when it terminates or reaches the config's duration.
    """
    from baselines.controller import make_controller
    from gear_env.registry import spec

    env = make_env()
    controller = make_controller(
        env_name, controller_name, env.config, scales=spec(env_name).observation_scales(env.config)
    )
    obs, info = env.reset(seed=seed)
    controller.reset(1)
    observations, rewards, actions = [obs.astype(np.float64)], [], []
    infos = {key: [value] for key, value in info.items()}
    metrics = {}
    for _ in range(env.core.duration_steps):
        action = controller.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs.astype(np.float64))
        rewards.append(reward)
        actions.append(float(action[0]))
        metrics = info.pop("metrics", metrics)
        for key, value in info.items():
            infos[key].append(value)
        if terminated or truncated:
            break
    return (
        np.array(observations),
        np.array(rewards),
        np.array(actions),
        {key: np.array(values, dtype=float) for key, values in infos.items()},
        metrics,
    )


def _jsonable(value):
    if isinstance(value, bool | np.bool_):
        return bool(value)
    value = float(value)
    return value if np.isfinite(value) else repr(value)  # NaN times as "nan"


def digest(arrays) -> str:
    """SHA-256 of the float64 bytes of ``arrays``, in order."""
    h = hashlib.sha256()
    for array in arrays:
        h.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return h.hexdigest()


def case_digest(name: str, recorded: dict) -> str:
    """:func:`digest` of case ``name`` run now, over the series ``recorded`` (its record) names, in its order."""
    make, _ = {**retraction_cases(), **actuator_cases()}[name]
    run = make()
    return digest([run.series[key] for key in recorded["series_names"]])


def episode_digest(name: str, recorded: dict) -> str:
    """:func:`digest` of episode ``name`` run now, over the columns and the ``info`` keys ``recorded`` names."""
    make_env, env_name, controller, seed = episode_cases()[name]
    observations, rewards, actions, infos, _ = run_episode(make_env, env_name, controller, seed)
    return digest([observations, rewards, actions, *(infos[key] for key in recorded["info"])])


def record(run, samples) -> dict:
    """The metrics and the sampled series of one trajectory, and the digest of all of it."""
    index = list(samples)
    return {
        "metrics": {name: _jsonable(value) for name, value in run.metrics.items()},
        "digest": digest(run.series.values()),
        "series_names": list(run.series),
        "samples": index,
        "time": [float(t) for t in run.time[index]],
        "series": {name: [float(v) for v in np.asarray(values)[index]] for name, values in run.series.items()},
    }


def record_episode(observations, rewards, actions, infos, metrics) -> dict:
    """The metrics, the reward sum and the sampled observations, rewards, actions and info of one episode."""
    steps = len(rewards)
    index = sorted({min(k, steps) for k in EPISODE_SAMPLES})
    step_index = [k for k in index if k < steps]
    return {
        "steps": steps,
        "metrics": {name: _jsonable(value) for name, value in metrics.items()},
        "return": float(np.sum(rewards)),
        "digest": digest([observations, rewards, actions, *infos.values()]),
        "samples": index,
        "observations": [[float(v) for v in observations[k]] for k in index],
        "reward_samples": step_index,
        "rewards": [float(rewards[k]) for k in step_index],
        "actions": [float(actions[k]) for k in step_index],
        "info": {key: [float(values[k]) for k in index] for key, values in infos.items()},
    }


def main() -> None:
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False).stdout.strip()
    data = {
        "about": "v0 retraction and actuator figures recorded before the in-service retraction physics (issue 17); "
        "made by tests/data/make_v0_retraction_reference.py",
        "commit": commit,
        "machine": f"{platform.machine()} {platform.processor()} python {sys.version.split()[0]}",
        "cases": {},
        "episodes": {},
    }
    for name, (make, samples) in {**retraction_cases(), **actuator_cases()}.items():
        data["cases"][name] = record(make(), samples)
    for name, (make_env, env_name, controller, seed) in episode_cases().items():
        data["episodes"][name] = record_episode(*run_episode(make_env, env_name, controller, seed))
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({len(data['cases'])} trajectories, {len(data['episodes'])} episodes)")


if __name__ == "__main__":
    main()
