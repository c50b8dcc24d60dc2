"""Speed of the environments: :func:`env_speed` (called by ``python -m gear_env.speed``).

Measured in one process, after a warm-up that loads the compiled kernels:

* the single environment through ``gymnasium.make`` (with its TimeLimit,
  OrderEnforcing and PassiveEnvChecker wrappers) with a fixed action, against
  ``gymnasium.make("Pendulum-v1")`` with pre-sampled actions, and the bare
  environment too, for each registered id;
* the native vector environment's env-steps per second at several
  batch sizes (a fixed action, metrics recording on, as by default).

Rates are the best of a few repeats, wall clock.
"""

import time

import gymnasium as gym
import numpy as np

from gear_env.envs import register_envs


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


#: Registered ids and the episode length that bounds an untimed-reset run.
IDS = {"gear_env/DropTest-v0": 1500, "gear_env/Retraction-v0": 1200, "gear_env/Actuator-v0": 931}
#: A fixed action per id that keeps the episode going for the whole timing (the retraction stalls at 0.3).
FIXED_ACTION = {"gear_env/DropTest-v0": 0.0, "gear_env/Retraction-v0": 0.3, "gear_env/Actuator-v0": 0.5}


def _prefix(env_id: str) -> str:
    return env_id.split("/")[1].split("-")[0].lower()


def env_speed(steps: int = 1000, vector_sizes=(1, 64, 1024, 4096), vector_steps: int = 200, repeats: int = 5) -> dict:
    """Steps per second of the single and vector environments of every id (a dict of floats).

    The drop test's keys are unprefixed (``single_env_steps_per_s``, ...); the
    others carry their id (``retraction_single_env_steps_per_s``, ...).
    """
    register_envs()
    pendulum = gym.make("Pendulum-v1")
    pendulum.reset(seed=0)
    pendulum.action_space.seed(0)
    sampled = [pendulum.action_space.sample() for _ in range(steps)]
    results = {"pendulum_steps_per_s": _single_rate(pendulum, sampled, steps, repeats)}
    for env_id, episode in IDS.items():
        prefix = "" if env_id == "gear_env/DropTest-v0" else _prefix(env_id) + "_"
        fixed = np.full(1, FIXED_ACTION[env_id], dtype=np.float32)
        # Keep ``n`` inside one episode, so that no reset is timed.
        n = min(steps, episode - 1)
        single = gym.make(env_id)
        results[prefix + "single_env_steps_per_s"] = _single_rate(single, [fixed] * n, n, repeats)
        results[prefix + "single_env_unwrapped_steps_per_s"] = _single_rate(single.unwrapped, [fixed] * n, n, repeats)
        results[prefix + "single_env_over_pendulum"] = (
            results[prefix + "single_env_steps_per_s"] / results["pendulum_steps_per_s"]
        )
        for size in vector_sizes:
            envs = gym.make_vec(env_id, num_envs=size)
            actions = np.full((size, 1), FIXED_ACTION[env_id], dtype=np.float32)
            envs.reset(seed=0)
            for _ in range(10):
                envs.step(actions)

            def run(envs=envs, actions=actions):
                for _ in range(vector_steps):
                    envs.step(actions)

            # 10 + reps·vector_steps stays inside the episode: no autoreset inside the timing.
            reps = max(1, min(repeats, (episode - 10) // vector_steps))
            results[f"{prefix}vector_env_steps_per_s_n{size}"] = size * _best_rate(run, vector_steps, reps)
            envs.close()
    return results


if __name__ == "__main__":
    for name, value in env_speed().items():
        print(f"{name:40s} {value:,.4g}")
