"""Speed benchmark of the physics core and the environments: ``python -m gear_env.speed [--out DIR]``.

Prints what it measures and writes it as JSON: ``--out DIR`` writes
``DIR/speed.json`` and ``DIR/speed.md`` (:func:`write_markdown`, the table the
docs include); ``--out FILE.json`` writes that JSON file alone (``speed.json``
by default).  Compilation is excluded: every kernel is called once before
timing (numba caches the machine code on disk, so only the first run on a
machine compiles).  Timings are the best of a few repeats, wall clock, on the
measuring machine's cores.

Measured (:func:`drop_speed`):

* one passive 1.5 s drop test through :func:`gear_env.simulate.drop_test`
  (everything a user gets: integration, forces, metrics);
* the same model integrated by ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6),
  calling the same derivative kernel;
* 4,096 drops with randomized sink rates and masses integrated as one batch by
  the core (:func:`gear_env.physics.integrate.trajectory`) against one drop
  integrated by the same function;

and (:func:`env_speed`) every registered id of :data:`gear_env.registry.VERSIONS`:

* the single environment through ``gymnasium.make`` (with its TimeLimit,
  OrderEnforcing and PassiveEnvChecker wrappers) with the registry's fixed
  ``speed_action``, and the bare environment too;
* the native vector environment's env-steps per second at several
  batch sizes (the fixed action, metrics recording on, as by default),
  after one whole episode, so that the first touch of the recording
  buffer's memory (paid once per environment) stays out of the timing;
* (:func:`autoreset_speed`) the vector environment at N = 4,096 over one
  whole episode of every member and the autoreset step after it, every
  scenario knob randomized (:data:`RANDOMIZED_RANGES`), so that the timing
  includes the episode ends (their metrics) and the randomized resets.

The reference is Gymnasium's ``Pendulum-v1`` measured in the same run the
way the speed issue measures it and the way our single environments are:
``gymnasium.make("Pendulum-v1")`` with its default wrappers (TimeLimit at 200
steps, OrderEnforcing, PassiveEnvChecker), actions sampled before the
timing, and the loop a user writes, resetting when an episode ends (one
reset per 200 steps, inside the timing).  It is sampled before each
environment and after each one's autoreset timing, and the fastest sample is
the reference (:func:`with_reference`).  Every ratio (``× Pendulum-v1``, the
targets) divides a figure of this run by that reference of this run:
absolute rates move from machine to machine and with the load, ratios much
less.  :data:`TARGETS` are issue 18's and :data:`VERSION_TARGETS` issue 14's (the in-service drop's
vector rate against the laboratory drop's), printed as pass/fail lines.

Why the batch is not hundreds of times faster per drop than a single drop:
the single drop runs in the same compiled integrator as the batch (that is
what makes it 8 times faster than ``solve_ivp`` and the single environment
as fast as Pendulum), so there is no interpreter overhead left for batching to
amortize; the batch gains what threading over the cores gives.
"""

import argparse
import datetime
import json
import os
import platform
import shlex
import sys
import time
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from gear_env import presets, simulate
from gear_env.envs import register_envs
from gear_env.physics import drop as dp
from gear_env.physics import integrate
from gear_env.registry import VERSIONS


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


def pendulum_rate(steps: int = 1000, repeats: int = 5) -> float:
    """Steps per second of ``gymnasium.make("Pendulum-v1")`` with pre-sampled actions, resetting at episode ends."""
    pendulum = gym.make("Pendulum-v1")
    pendulum.reset(seed=0)
    pendulum.action_space.seed(0)
    sampled = [pendulum.action_space.sample() for _ in range(steps)]

    def run():
        pendulum.reset(seed=0)
        for action in sampled:
            _, _, terminated, truncated, _ = pendulum.step(action)
            if terminated or truncated:
                pendulum.reset()

    run()  # warm-up
    rate = _best_rate(run, steps, repeats)
    pendulum.close()
    return rate


def with_reference(results: dict, samples: list) -> dict:
    """``results`` with Pendulum-v1's figures first, from its ``samples`` (steps/s) taken through the run.

    ``pendulum_steps_per_s``, the reference of every ratio, is the fastest sample: each figure is the best
    of its repeats, so the reference is too, and a reference caught in one slow moment would inflate every
    ratio (one run here measured Pendulum-v1 at 59 k steps/s against 101 k an hour before, and three targets
    passed that fail against the faster reference).  ``pendulum_slowest_steps_per_s`` and
    ``pendulum_samples`` say how much the machine moved during the run.
    """
    figures = {
        "pendulum_steps_per_s": max(samples),
        "pendulum_slowest_steps_per_s": min(samples),
        "pendulum_samples": len(samples),
    }
    figures.update((name, value) for name, value in results.items() if name not in figures)
    return figures


def env_speed(
    steps: int = 1000,
    vector_sizes=(1, 64, 1024, 4096),
    vector_steps: int = 200,
    repeats: int = 5,
    pendulum: list | None = None,
) -> dict:
    """Steps per second of the single and vector environments of every registered environment (a dict of floats).

    ``DropTest-v0``'s keys are unprefixed (``single_env_steps_per_s``, ...); the
    others carry their name (``retraction_single_env_steps_per_s``, ...) and a
    later version its number too (``droptest_v1_vector_env_steps_per_s_n4096``).
    Pendulum-v1 is sampled before each environment and after the last (appended to ``pendulum``, a fresh
    list by default), and the results carry :func:`with_reference` of every sample in that list.
    """
    register_envs()
    pendulum = [] if pendulum is None else pendulum
    results = {}
    for env in VERSIONS.values():
        pendulum.append(pendulum_rate(steps, repeats))
        prefix = key_prefix(env)
        episode = env.max_episode_steps
        fixed = np.full(1, env.speed_action, dtype=np.float32)
        # Keep ``n`` inside one episode, so that no reset is timed.
        n = min(steps, episode - 1)
        single = gym.make(env.id)
        results[prefix + "single_env_steps_per_s"] = _single_rate(single, [fixed] * n, n, repeats)
        results[prefix + "single_env_unwrapped_steps_per_s"] = _single_rate(single.unwrapped, [fixed] * n, n, repeats)
        for size in vector_sizes:
            envs = gym.make_vec(env.id, num_envs=size)
            actions = np.full((size, 1), env.speed_action, dtype=np.float32)
            # One whole episode first: the recording buffer's pages are touched once, a one-time cost as
            # compilation is (0.8-1.9 ms a step at N = 4,096 on a VM whose fresh memory faults slowly).
            envs.reset(seed=0)
            for _ in range(episode):
                envs.step(actions)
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
    pendulum.append(pendulum_rate(steps, repeats))
    return with_reference(results, pendulum)


#: Scenario ranges of :func:`autoreset_speed` by environment name (each version randomizes its v0 knobs).
RANDOMIZED_RANGES = {
    "DropTest": {"sink_rate_range": (2.4384, 3.6576), "sprung_mass_scale_range": (0.85, 1.15)},
    "Retraction": {
        "pitch_attitude_range": (0.1, 0.3),
        "load_factor_range": (0.8, 2.0),
        "airspeed_range": (60.0, 100.0),
        "hinge_friction_scale_range": (0.5, 1.5),
        "supply_pressure_range": (1.9e7, 2.2e7),
    },
    "Actuator": {"amplitude_range": (0.05, 0.15)},
}


def autoreset_speed(size: int = 4096, pendulum: list | None = None, pendulum_steps: int = 1000) -> dict:
    """Env-steps per second of every registered id's vector environment over whole episodes with autoreset.

    ``size`` members with :data:`RANDOMIZED_RANGES`, the fixed ``speed_action``, metrics on; timed from the
    first reset over ``max_episode_steps + 1`` steps: every member's whole episode (terminated or truncated,
    its metrics computed) and the autoreset step that starts its next, randomized, episode.  Keys
    ``{prefix}autoreset_env_steps_per_s_n{size}`` (:func:`key_prefix`), and :func:`with_reference` of
    ``pendulum`` with a sample of ``pendulum_steps`` steps after each environment appended.
    """
    register_envs()
    pendulum = [] if pendulum is None else pendulum
    results = {}
    for env in VERSIONS.values():
        envs = gym.make_vec(env.id, num_envs=size, **RANDOMIZED_RANGES[env.name])
        actions = np.full((size, 1), env.speed_action, dtype=np.float32)
        envs.reset(seed=0)
        envs.step(actions)  # compiled already; the first step's own costs stay out
        envs.reset(seed=1)
        steps = env.max_episode_steps + 1
        start = time.perf_counter()
        for _ in range(steps):
            envs.step(actions)
        results[f"{key_prefix(env)}autoreset_env_steps_per_s_n{size}"] = size * steps / (time.perf_counter() - start)
        envs.close()
        pendulum.append(pendulum_rate(pendulum_steps))
    return with_reference(results, pendulum)


#: Issue 18's targets: ``(figure, reference, minimum ratio, environment names)``; a reference of ``None`` is
#: Pendulum-v1.  ``{p}`` is each registered id's :func:`key_prefix` (every version of the names alike).
TARGETS = (
    ("{p}vector_env_steps_per_s_n4096", None, 32.0, ("DropTest",)),
    ("{p}single_env_steps_per_s", None, 2.0, ("DropTest",)),
    ("{p}vector_env_steps_per_s_n4096", None, 10.0, ("Retraction",)),
    ("{p}vector_env_steps_per_s_n4096", None, 32.0, ("Actuator",)),
    ("{p}vector_env_steps_per_s_n1", "{p}single_env_steps_per_s", 1.0, ("DropTest", "Retraction", "Actuator")),
)


#: Issue 14's target between versions: ``(figure, reference, minimum ratio)``, both measured in the same run.
VERSION_TARGETS = (("droptest_v1_vector_env_steps_per_s_n4096", "vector_env_steps_per_s_n4096", 0.5),)


def check_targets(environments: dict) -> list:
    """Each measured target of :data:`TARGETS` for every registered id, then of :data:`VERSION_TARGETS`:
    ``{figure, reference, ratio, minimum, passed}``.

    ``environments`` is :func:`env_speed`'s result (and :func:`autoreset_speed`'s); a figure it lacks (a
    batch size not measured) is skipped.
    """
    pairs = []
    for env in VERSIONS.values():
        prefix = key_prefix(env)
        for figure, reference, minimum, names in TARGETS:
            if env.name in names:
                reference = "pendulum_steps_per_s" if reference is None else reference.format(p=prefix)
                pairs.append((figure.format(p=prefix), reference, minimum))
    checks = []
    for figure, reference, minimum in pairs + list(VERSION_TARGETS):
        if figure not in environments or reference not in environments:
            continue
        ratio = environments[figure] / environments[reference]
        checks.append(
            {"figure": figure, "reference": reference, "ratio": ratio, "minimum": minimum, "passed": ratio >= minimum}
        )
    return checks


def key_prefix(env) -> str:
    """The prefix of an environment's keys in :func:`env_speed`'s results."""
    if env.name == "DropTest" and env.version == 0:
        return ""
    return env.name.lower() + "_" + (f"v{env.version}_" if env.version else "")


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``; else :func:`platform.processor` or the machine type)."""
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def _format(value) -> str:
    """Four significant figures; rates and other large floats in full with thousands separators."""
    if not isinstance(value, float):
        return f"{value}"
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.4g}"


def markdown_table(results: dict, command: str, date: str | None = None, cpu: str | None = None) -> str:
    """The Markdown of :func:`write_markdown`: a provenance line, then every measured figure.

    One row per figure of every section but ``machine`` (whose facts are in the
    provenance line), with its ratio to ``pendulum_steps_per_s`` where the figure
    is a steps-per-second figure and Pendulum-v1 was measured.
    """
    machine = results.get("machine", {})
    date = datetime.date.today().isoformat() if date is None else date
    cpu = cpu_model() if cpu is None else cpu
    pendulum = results.get("environments", {}).get("pendulum_steps_per_s")
    lines = [
        f"Measured by `{command}` on {date}: {cpu}, {machine.get('cpus', os.cpu_count())} cores, "
        f"Python {machine.get('python', platform.python_version())}.",
        "",
        "| Section | Figure | Value | × Pendulum-v1 |",
        "|---|---|--:|--:|",
    ]
    for section, values in results.items():
        if section in ("machine", "targets"):
            continue
        for name, value in values.items():
            ratio = f"{value / pendulum:,.3g}" if pendulum and "steps_per_s" in name else ""
            lines.append(f"| {section} | `{name}` | {_format(value)} | {ratio} |")
    if results.get("targets"):
        lines += ["", "| Target | Ratio | Minimum | Met |", "|---|--:|--:|---|"]
        for check in results["targets"]:
            met = "yes" if check["passed"] else "no"
            target = f"`{check['figure']}` / `{check['reference']}`"
            lines.append(f"| {target} | {check['ratio']:,.3g} | {check['minimum']:g} | {met} |")
    return "\n".join(lines) + "\n"


def write_markdown(results: dict, path, command: str, **kwargs) -> Path:
    """Write :func:`markdown_table` of ``results`` to ``path``; return the path."""
    path = Path(path)
    path.write_text(markdown_table(results, command, **kwargs))
    return path


def _sizes(text: str) -> tuple:
    return tuple(int(size) for size in text.split(","))


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out",
        default="speed.json",
        help="a directory to write speed.json and speed.md into, or a .json file to write alone (default: speed.json)",
    )
    parser.add_argument("--batch", type=int, default=4096, help="drops in the batch (default: 4096)")
    parser.add_argument("--no-envs", action="store_true", help="skip the environment measurements")
    parser.add_argument("--steps", type=int, default=1000, help="single-environment steps timed (default: 1000)")
    parser.add_argument(
        "--vector-sizes", type=_sizes, default=(1, 64, 1024, 4096), help="vector batch sizes (default: 1,64,1024,4096)"
    )
    parser.add_argument("--vector-steps", type=int, default=200, help="vector steps timed (default: 200)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats of each environment timing (default: 5)")
    parser.add_argument(
        "--autoreset-size",
        type=int,
        default=4096,
        help="vector size of the whole-episode autoreset timing, 0 to skip it (default: 4096)",
    )
    args = parser.parse_args(argv)
    results = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "processor": platform.machine()},
        "drop_test": drop_speed(args.batch),
    }
    if not args.no_envs:
        pendulum = []
        results["environments"] = env_speed(args.steps, args.vector_sizes, args.vector_steps, args.repeats, pendulum)
        if args.autoreset_size > 0:
            # Its reference figures are those of every sample of the run, the environments' included.
            results["environments"].update(autoreset_speed(args.autoreset_size, pendulum, args.steps))
        results["targets"] = check_targets(results["environments"])
    for section, values in results.items():
        if section == "targets":
            continue
        print(f"[{section}]")
        for name, value in values.items():
            print(f"  {name:40s} {value:.6g}" if isinstance(value, float) else f"  {name:40s} {value}")
    for check in results.get("targets", ()):
        verdict = "PASS" if check["passed"] else "FAIL"
        print(
            f"{verdict} {check['figure']} / {check['reference']} = {check['ratio']:.3g} (at least {check['minimum']:g})"
        )
    out = Path(args.out)
    if out.suffix == ".json" or out.is_file():
        paths = [out]
    else:
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "speed.json", out / "speed.md"]
    with open(paths[0], "w") as handle:
        json.dump(results, handle, indent=2)
    if len(paths) > 1:
        command = shlex.join(["python", "-m", "gear_env.speed", *(sys.argv[1:] if argv is None else argv)])
        write_markdown(results, paths[1], command)
    for path in paths:
        print(f"wrote {path}")
    return results


if __name__ == "__main__":
    main()
