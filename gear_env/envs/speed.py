"""Speed of the drop-test environments: :func:`env_speed` (called by ``python -m gear_env.speed``).

Measured in one process, after a warm-up that loads the compiled kernels:

* the single environment through ``gymnasium.make`` (with its TimeLimit,
  OrderEnforcing and PassiveEnvChecker wrappers) with a fixed action, against
  ``gymnasium.make("Pendulum-v1")`` with pre-sampled actions, and the bare
  :class:`~gear_env.envs.DropTestEnv` too;
* :class:`~gear_env.envs.DropTestVectorEnv` env-steps per second at several
  batch sizes (a fixed action, metrics recording on, as by default).

Rates are the best of a few repeats, wall clock.
"""

import time

import gymnasium as gym
import numpy as np

from gear_env.envs import DropTestEnv, DropTestVectorEnv, register_envs


def _best_rate(run, steps: int, repeats: int) -> float:
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = max(best, steps / (time.perf_counter() - start))
    return best


def _single_rate(env, actions, steps: int, repeats: int) -> float:
    def run():
        env.reset(seed=0)
        for k in range(steps):
            env.step(actions[k])

    run()  # warm-up
    return _best_rate(run, steps, repeats)


def env_speed(steps: int = 1000, vector_sizes=(1, 64, 1024, 4096), vector_steps: int = 200, repeats: int = 5) -> dict:
    """Steps per second of the single and vector environments (a dict of floats)."""
    register_envs()
    fixed = np.zeros(1, dtype=np.float32)
    gear = gym.make("gear_env/DropTest-v0")
    pendulum = gym.make("Pendulum-v1")
    pendulum.reset(seed=0)
    pendulum.action_space.seed(0)
    sampled = [pendulum.action_space.sample() for _ in range(steps)]
    # Episodes of the drop test last 1500 steps: keep ``steps`` inside one, so that no reset is timed.
    steps = min(steps, 1499)
    results = {
        "single_env_steps_per_s": _single_rate(gear, [fixed] * steps, steps, repeats),
        "single_env_unwrapped_steps_per_s": _single_rate(DropTestEnv(), [fixed] * steps, steps, repeats),
        "pendulum_steps_per_s": _single_rate(pendulum, sampled, steps, repeats),
    }
    results["single_env_over_pendulum"] = results["single_env_steps_per_s"] / results["pendulum_steps_per_s"]
    for n in vector_sizes:
        envs = DropTestVectorEnv(n)
        actions = np.zeros((n, 1), dtype=np.float32)
        envs.reset(seed=0)
        for _ in range(10):
            envs.step(actions)

        def run(envs=envs, actions=actions):
            for _ in range(vector_steps):
                envs.step(actions)

        # 10 + repeats·vector_steps stays below 1500: no autoreset inside the timing.
        reps = max(1, min(repeats, (1490 // vector_steps)))
        results[f"vector_env_steps_per_s_n{n}"] = n * _best_rate(run, vector_steps, reps)
        envs.close()
    return results


if __name__ == "__main__":
    for name, value in env_speed().items():
        print(f"{name:40s} {value:,.4g}")
