"""Speed benchmark of the physics core: ``python -m gear_env.speed [--out FILE]``.

Prints what it measures and writes it to a JSON file (``speed.json`` by
default).  Compilation is excluded: every kernel is called once before timing
(numba caches the machine code on disk, so only the first run on a machine
compiles).  Timings are the best of a few repeats, wall clock, on this
machine's cores.

Measured:

* one passive 1.5 s drop test through :func:`gear_env.simulate.drop_test`
  (everything a user gets: integration, forces, metrics);
* the same model integrated by ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6),
  calling the same derivative kernel;
* 4,096 drops with randomized sink rates and masses integrated as one batch by
  the core (:func:`gear_env.physics.integrate.trajectory`) against one drop
  integrated by the same function;
* the environments (:func:`gear_env.envs.speed.env_speed`): single-environment
  steps per second next to Gymnasium's ``Pendulum-v1`` in the same run, and
  vector env-steps per second at several batch sizes.

Why the batch is not hundreds of times faster per drop than a single drop:
the single drop runs in the same compiled integrator as the batch (that is
what makes it 8 times faster than ``solve_ivp`` and the single environment
as fast as Pendulum), so there is no interpreter overhead left for batching to
amortize; the batch gains what threading over the cores gives.
"""

import argparse
import json
import os
import platform
import time
from dataclasses import replace

import numpy as np

from gear_env import presets, simulate
from gear_env.physics import drop as dp
from gear_env.physics import integrate


def best_time(function, repeats: int = 3) -> float:
    """Smallest wall time (s) of ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def randomized_drops(count: int, seed: int = 0):
    """``count`` drop tests with sink rates 6–12 ft/s and masses ±20 % about the paper's."""
    rng = np.random.default_rng(seed)
    base = presets.F15_DROP_TEST
    configs = []
    for sink, scale in zip(rng.uniform(1.83, 3.66, count), rng.uniform(0.8, 1.2, count), strict=True):
        drop = replace(base.drop, sink_rate=float(sink), sprung_mass=base.drop.sprung_mass * float(scale))
        configs.append(replace(base, drop=drop))
    return configs


def _batch(configs):
    params = np.stack([dp.pack_drop(c) for c in configs])
    state = np.stack([dp.drop_initial_state(c, c.strut.orifice_area) for c in configs])
    command = params[:, [dp.st.ORIFICE_AREA]].copy()
    return state, params, command


def drop_speed(batch_size: int = 4096) -> dict:
    config = presets.F15_DROP_TEST
    n_steps = int(round(config.duration / config.time_step))
    simulate.drop_test(config)  # compile
    single_simulation = best_time(lambda: simulate.drop_test(config))

    params = dp.pack_drop(config)
    command = np.array([config.strut.orifice_area])
    y0 = dp.drop_initial_state(config, config.strut.orifice_area)

    def rhs(t, y):
        out = np.empty_like(y)
        dp.drop_derivatives(y, params, command, out)
        return out

    from scipy.integrate import solve_ivp

    solve_ivp_time = best_time(lambda: solve_ivp(rhs, (0.0, config.duration), y0, rtol=1e-6), repeats=1)

    def integrate_batch(state, params, command):
        return integrate.trajectory(
            integrate.DROP_TEST, state, params, command, config.time_step, config.max_substep, n_steps
        )

    one = _batch([config])
    many = _batch(randomized_drops(batch_size))
    integrate_batch(*one)
    integrate_batch(*many)
    single_core = best_time(lambda: integrate_batch(*one))
    batch_total = best_time(lambda: integrate_batch(*many), repeats=2)
    per_drop = batch_total / batch_size
    return {
        "drop_duration_s": config.duration,
        "time_step_s": config.time_step,
        "max_substep_s": config.max_substep,
        "single_drop_test_s": single_simulation,
        "solve_ivp_rk45_rtol1e-6_s": solve_ivp_time,
        "single_drop_speedup_over_solve_ivp": solve_ivp_time / single_simulation,
        "core_single_drop_s": single_core,
        "batch_size": batch_size,
        "core_batch_total_s": batch_total,
        "core_batch_per_drop_s": per_drop,
        "batch_speedup_per_drop": single_core / per_drop,
        "batch_env_steps_per_s": batch_size * n_steps / batch_total,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="speed.json", help="JSON file to write (default: speed.json)")
    parser.add_argument("--batch", type=int, default=4096, help="drops in the batch (default: 4096)")
    parser.add_argument("--no-envs", action="store_true", help="skip the environment measurements")
    args = parser.parse_args(argv)
    results = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "processor": platform.machine()},
        "drop_test": drop_speed(args.batch),
    }
    if not args.no_envs:
        from gear_env.envs.speed import env_speed

        results["environments"] = env_speed()
    for section, values in results.items():
        print(f"[{section}]")
        for name, value in values.items():
            print(f"  {name:40s} {value:.6g}" if isinstance(value, float) else f"  {name:40s} {value}")
    with open(args.out, "w") as handle:
        json.dump(results, handle, indent=2)
    print(f"wrote {args.out}")
    return results


if __name__ == "__main__":
    main()
