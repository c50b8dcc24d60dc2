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
  calling the same derivative kernel (left out where scipy is not installed);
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
  whole episode of every member and the autoreset step after it, with the
  scenarios randomized (:data:`RANDOMIZED_RANGES`: DropTest's sink rate and
  sprung mass, both versions, their other knobs at the preset's values;
  every knob of Retraction and Actuator), so that the timing includes the
  episode ends (their metrics) and the randomized resets.

The reference is Gymnasium's ``Pendulum-v1`` measured in the same run the
way the speed issue measures it and the way our single environments are:
``gymnasium.make("Pendulum-v1")`` with its default wrappers (TimeLimit at 200
steps, OrderEnforcing, PassiveEnvChecker), actions sampled before the
timing, and the loop a user writes, resetting when an episode ends (one
reset per 200 steps, inside the timing).  It is timed beside every figure
(:class:`PendulumReference`): each repeat of a figure's timing is preceded
(after its untimed preparation) and followed by Pendulum-v1, and the
figure's ratio (``× Pendulum-v1``, the targets) is the median over its
repeats of its rate over the mean of the Pendulum rates just before and
after it.  This machine's speed switches
between two levels about 1.5 apart every second or so, so a figure and a
reference timed seconds apart can land on different levels; absolute rates
move from machine to machine and with the load, ratios timed side by side
much less.  :data:`TARGETS` are issue 18's and :data:`VERSION_TARGETS` issue 14's (the in-service drop's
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
from gear_env._argparse import non_negative_int, positive_int, positive_ints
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


class PendulumReference:
    """The run's reference, Gymnasium's ``Pendulum-v1``, timed beside every figure.

    :meth:`measure` times a figure's repeats, each between two samples of Pendulum-v1 (the one before as long
    as the previous repeat, :attr:`FIRST_BEFORE` before the first; the one after as long as the repeat), and
    records the figure's ratio: the median over the repeats of the figure's rate over the mean of the
    Pendulum rates just before and after that repeat.  :attr:`samples` are the Pendulum rates (steps/s).
    """

    #: Length (s) of the Pendulum sample before a figure's first repeat, whose own length is not known yet.
    FIRST_BEFORE = 0.05

    def __init__(self, actions: int = 200, seed: int = 0):
        self.env = gym.make("Pendulum-v1")
        self.env.reset(seed=seed)
        self.env.action_space.seed(seed)
        self._actions = [self.env.action_space.sample() for _ in range(actions)]
        self.samples = []
        self.ratios = {}
        self._pendulum_rate(0.05)  # warm-up

    def _pendulum_rate(self, duration: float) -> float:
        """Steps per second over whole passes of the sampled actions lasting at least ``duration`` s."""
        env, steps = self.env, 0
        start = time.perf_counter()
        while True:
            for action in self._actions:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            steps += len(self._actions)
            elapsed = time.perf_counter() - start
            if elapsed >= duration:
                return steps / elapsed

    def _sample(self, duration: float) -> float:
        rate = self._pendulum_rate(duration)
        self.samples.append(rate)
        return rate

    def measure(self, name: str, run, steps: int, repeats: int, prepare=None) -> float:
        """The best rate of ``repeats`` timings of ``run`` (``steps`` steps each); its ratio goes to :attr:`ratios`.

        ``prepare``, if given, is called before each timing, untimed, and before its Pendulum sample.
        """
        rates, ratios = [], []
        duration = self.FIRST_BEFORE
        for _ in range(repeats):
            if prepare is not None:
                prepare()
            # Sampled here, after everything untimed: a sample from before the figure's warm-up (compilation,
            # a whole episode) was seconds old, and this machine's speed changes level every second or so.
            before = self._sample(duration)
            start = time.perf_counter()
            run()
            elapsed = time.perf_counter() - start
            after = self._sample(elapsed)
            rates.append(steps / elapsed)
            ratios.append(rates[-1] / (0.5 * (before + after)))
            duration = elapsed
        self.ratios[name] = float(np.median(ratios))
        return max(rates)

    def figures(self) -> dict:
        """Pendulum-v1's own figures: the fastest and slowest sample (steps/s) and their number."""
        return {
            "pendulum_steps_per_s": max(self.samples),
            "pendulum_slowest_steps_per_s": min(self.samples),
            "pendulum_samples": len(self.samples),
        }

    def all_ratios(self) -> dict:
        """Every figure's ratio, Pendulum-v1's own first (1, and the slowest sample over the fastest)."""
        slowest = min(self.samples) / max(self.samples)
        return {"pendulum_steps_per_s": 1.0, "pendulum_slowest_steps_per_s": slowest, **self.ratios}

    def close(self):
        self.env.close()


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


def drop_speed(batch_size: int = 4096, reference: PendulumReference | None = None) -> dict:
    """Timings of the passive drop test: one simulation, ``solve_ivp`` (with scipy), the core on one drop and a batch.

    With a ``reference``, the batch is timed beside Pendulum-v1 and its ``batch_env_steps_per_s`` gets a ratio.
    """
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

    comparison = {}
    try:
        from scipy.integrate import solve_ivp
    except ImportError:  # a core install (no scipy): the comparison is left out, the rest is timed
        pass
    else:
        # Compiled first: called from Python on one row, the derivative is a specialization of its own, and a
        # cold cache compiled it inside the timing (2.1 s "for solve_ivp" on a first run, 0.02 s after).
        rhs(0.0, y0)
        solve_ivp_time = best_time(lambda: solve_ivp(rhs, (0.0, config.duration), y0, rtol=1e-6), repeats=1)
        comparison["solve_ivp_rk45_rtol1e-6_s"] = solve_ivp_time
        comparison["single_drop_speedup_over_solve_ivp"] = solve_ivp_time / single_simulation

    def integrate_batch(state, params, command):
        return integrate.trajectory(
            integrate.DROP_TEST, state, params, command, config.time_step, config.max_substep, n_steps
        )

    one = _batch([config])
    many = _batch(randomized_drops(batch_size))
    integrate_batch(*one)
    integrate_batch(*many)
    single_core = best_time(lambda: integrate_batch(*one))
    work = batch_size * n_steps
    if reference is None:
        batch_total = best_time(lambda: integrate_batch(*many), repeats=2)
    else:
        batch_total = work / reference.measure("batch_env_steps_per_s", lambda: integrate_batch(*many), work, 2)
    per_drop = batch_total / batch_size
    return {
        "drop_duration_s": config.duration,
        "time_step_s": config.time_step,
        "max_substep_s": config.max_substep,
        "single_drop_test_s": single_simulation,
        **comparison,
        "core_single_drop_s": single_core,
        "batch_size": batch_size,
        "core_batch_total_s": batch_total,
        "core_batch_per_drop_s": per_drop,
        "batch_speedup_per_drop": single_core / per_drop,
        "batch_env_steps_per_s": work / batch_total,
    }


def _single_rate(reference, name, env, actions, steps: int, repeats: int) -> float:
    def run():
        env.reset(seed=0)
        for k in range(steps):
            env.step(actions[k])

    run()  # warm-up
    return reference.measure(name, run, steps, repeats)


def _episode_chunks(envs, actions, episode: int, chunk: int):
    """``(prepare, run)``: ``run`` steps ``envs`` ``chunk`` times inside one episode, no autoreset in it;
    ``prepare`` (untimed) starts a fresh episode, reset and 10 steps, when the next chunk would reach its end."""
    stepped = episode

    def prepare():
        nonlocal stepped
        if stepped + chunk >= episode:
            envs.reset(seed=0)
            for _ in range(10):
                envs.step(actions)
            stepped = 10
        stepped += chunk

    def run():
        for _ in range(chunk):
            envs.step(actions)

    return prepare, run


def env_speed(
    steps: int = 1000,
    vector_sizes=(1, 64, 1024, 4096),
    vector_steps: int = 100,
    repeats: int = 9,
    reference: PendulumReference | None = None,
) -> dict:
    """Steps per second of the single and vector environments of every registered environment (a dict of floats).

    ``DropTest-v0``'s keys are unprefixed (``single_env_steps_per_s``, ...); the
    others carry their name (``retraction_single_env_steps_per_s``, ...) and a
    later version its number too (``droptest_v1_vector_env_steps_per_s_n4096``).
    Each figure is timed beside Pendulum-v1 by ``reference`` (a new :class:`PendulumReference` by
    default), which records the figures' ratios.
    """
    register_envs()
    reference = PendulumReference() if reference is None else reference
    results = {}
    for env in VERSIONS.values():
        prefix = key_prefix(env)
        episode = env.max_episode_steps
        fixed = np.full(1, env.speed_action, dtype=np.float32)
        # Keep ``n`` inside one episode, so that no reset is timed.
        n = min(steps, episode - 1)
        single = gym.make(env.id)
        for key, timed in (("single_env_steps_per_s", single), ("single_env_unwrapped_steps_per_s", single.unwrapped)):
            results[prefix + key] = _single_rate(reference, prefix + key, timed, [fixed] * n, n, repeats)
        for size in vector_sizes:
            envs = gym.make_vec(env.id, num_envs=size)
            actions = np.full((size, 1), env.speed_action, dtype=np.float32)
            # One whole episode first: the recording buffer's pages are touched once, a one-time cost as
            # compilation is (0.8-1.9 ms a step at N = 4,096 on a VM whose fresh memory faults slowly).
            envs.reset(seed=0)
            for _ in range(episode):
                envs.step(actions)
            chunk = min(vector_steps, episode - 11)
            prepare, run = _episode_chunks(envs, actions, episode, chunk)
            name = f"{prefix}vector_env_steps_per_s_n{size}"
            results[name] = reference.measure(name, run, size * chunk, repeats, prepare)
            envs.close()
    return results


#: Scenario ranges of :func:`autoreset_speed` by environment name, each version alike: DropTest's are 2 of
#: its knobs (v0 has 5, v1 9; the rest keep the preset's values), Retraction's and Actuator's all of theirs.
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


def autoreset_speed(size: int = 4096, reference: PendulumReference | None = None) -> dict:
    """Env-steps per second of every registered id's vector environment over whole episodes with autoreset.

    ``size`` members with :data:`RANDOMIZED_RANGES`, the fixed ``speed_action``, metrics on; timed from the
    first reset over ``max_episode_steps + 1`` steps: every member's whole episode (terminated or truncated,
    its metrics computed) and the autoreset step that starts its next, randomized, episode.  Keys
    ``{prefix}autoreset_env_steps_per_s_n{size}`` (:func:`key_prefix`), each timed once beside Pendulum-v1
    by ``reference`` (a new :class:`PendulumReference` by default).
    """
    register_envs()
    reference = PendulumReference() if reference is None else reference
    results = {}
    for env in VERSIONS.values():
        envs = gym.make_vec(env.id, num_envs=size, **RANDOMIZED_RANGES[env.name])
        actions = np.full((size, 1), env.speed_action, dtype=np.float32)
        envs.reset(seed=0)
        envs.step(actions)  # compiled already; the first step's own costs stay out
        envs.reset(seed=1)
        steps = env.max_episode_steps + 1

        def run(envs=envs, actions=actions, steps=steps):
            for _ in range(steps):
                envs.step(actions)

        name = f"{key_prefix(env)}autoreset_env_steps_per_s_n{size}"
        results[name] = reference.measure(name, run, size * steps, 1)
        envs.close()
    return results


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


def check_targets(ratios: dict) -> list:
    """Each measured target of :data:`TARGETS` for every registered id, then of :data:`VERSION_TARGETS`:
    ``{figure, reference, ratio, minimum, passed}``.

    ``ratios`` are the figures' ratios to Pendulum-v1 (:meth:`PendulumReference.all_ratios`, Pendulum's
    own 1), so a target between two figures is the ratio of their ratios: each timed beside Pendulum-v1,
    the machine's changes of speed between the two timings cancel.  A figure it lacks (a batch size not
    measured) is skipped.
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
        if figure not in ratios or reference not in ratios:
            continue
        ratio = ratios[figure] / ratios[reference]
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
    provenance line) and ``ratios``, with its ratio to Pendulum-v1 (``ratios``) where
    one was measured.
    """
    machine = results.get("machine", {})
    date = datetime.date.today().isoformat() if date is None else date
    cpu = cpu_model() if cpu is None else cpu
    ratios = results.get("ratios", {})
    how = (
        " × Pendulum-v1: the median over a figure's repeats of its rate over Pendulum-v1's timed just before and"
        " after it."
        if ratios
        else ""
    )
    lines = [
        f"Measured by `{command}` on {date}: {cpu}, {machine.get('cpus', os.cpu_count())} cores, "
        f"Python {machine.get('python', platform.python_version())}.{how}",
        "",
        "| Section | Figure | Value | × Pendulum-v1 |",
        "|---|---|--:|--:|",
    ]
    for section, values in results.items():
        if section in ("machine", "ratios", "targets"):
            continue
        for name, value in values.items():
            ratio = f"{ratios[name]:,.3g}" if name in ratios else ""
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


#: Defaults of the environment timings' options: with ``--no-envs`` they time nothing, so giving one is an error.
ENV_OPTION_DEFAULTS = {
    "steps": 1000,
    "vector_sizes": (1, 64, 1024, 4096),
    "vector_steps": 100,
    "repeats": 9,
    "autoreset_size": 4096,
}


def _parse(argv) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="gear-env-speed", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--out",
        default="speed.json",
        help="a directory to write speed.json and speed.md into, or a .json file to write alone (default: speed.json)",
    )
    parser.add_argument("--batch", type=positive_int, default=4096, help="drops in the batch (default: 4096)")
    parser.add_argument("--no-envs", action="store_true", help="skip the environment measurements")
    # Each default is None, to tell an option given with --no-envs from one left out.
    defaults = ENV_OPTION_DEFAULTS
    parser.add_argument(
        "--steps", type=positive_int, help=f"single-environment steps timed (default: {defaults['steps']})"
    )
    parser.add_argument(
        "--vector-sizes",
        type=positive_ints,
        help="vector batch sizes (default: " + ",".join(map(str, defaults["vector_sizes"])) + ")",
    )
    parser.add_argument(
        "--vector-steps", type=positive_int, help=f"vector steps timed (default: {defaults['vector_steps']})"
    )
    parser.add_argument(
        "--repeats",
        type=positive_int,
        help="repeats of each environment timing; the drop-test figures keep their own (3 of one drop, 2 of the "
        f"batch, 1 of solve_ivp) (default: {defaults['repeats']})",
    )
    parser.add_argument(
        "--autoreset-size",
        type=non_negative_int,
        help=f"vector size of the whole-episode autoreset timing, 0 to skip it (default: {defaults['autoreset_size']})",
    )
    args = parser.parse_args(argv)
    given = [f"--{name.replace('_', '-')}" for name in defaults if getattr(args, name) is not None]
    if args.no_envs and given:
        parser.error(f"{', '.join(given)} set the environment timings, which --no-envs skips")
    for name, default in defaults.items():
        if getattr(args, name) is None:
            setattr(args, name, default)
    # Made before measuring: a missing directory found at the end lost the whole run to a traceback.
    out = Path(args.out)
    single = out.suffix == ".json" or out.is_file()
    args.paths = [out] if single else [out / "speed.json", out / "speed.md"]
    try:
        args.paths[0].parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        parser.error(f"--out {args.out}: {error}")
    return args


def main(argv=None) -> int:
    """The ``gear-env-speed`` command: :func:`run`, then 0 (its wrapper exits with what this returns)."""
    run(argv)
    return 0


def run(argv=None) -> dict:
    """Measure, print and write the figures of the command line ``argv`` (``sys.argv[1:]`` by default); return them."""
    args = _parse(argv)
    # The reference is timed beside every rate, the core batch's included; with no environments, no ratios.
    reference = None if args.no_envs else PendulumReference()
    results = {
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "processor": platform.machine()},
        "drop_test": drop_speed(args.batch, reference),
    }
    if not args.no_envs:
        environments = env_speed(args.steps, args.vector_sizes, args.vector_steps, args.repeats, reference)
        if args.autoreset_size > 0:
            environments.update(autoreset_speed(args.autoreset_size, reference))
        results["environments"] = {**reference.figures(), **environments}
        results["ratios"] = reference.all_ratios()
        results["targets"] = check_targets(results["ratios"])
        reference.close()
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
    paths = args.paths
    with open(paths[0], "w") as handle:
        json.dump(results, handle, indent=2)
    if len(paths) > 1:
        command = shlex.join(["python", "-m", "gear_env.speed", *(sys.argv[1:] if argv is None else argv)])
        write_markdown(results, paths[1], command)
    for path in paths:
        print(f"wrote {path}")
    return results


if __name__ == "__main__":
    sys.exit(main())
