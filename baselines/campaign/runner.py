"""The campaign's runner: blocks of landings simulated as Ray tasks, gathered once each (:func:`run`).

The unit of simulation is a **block** of ``block_size`` landings (4,000 by default): block ``b`` holds
landings ``b·B … b·B + B − 1``, its conditions drawn by
:meth:`~baselines.campaign.distribution.FleetDistribution.draw` from ``(seed, b)``, and it is simulated
whole, as one native vector environment of ``B`` members (``gym.make_vec``) under one controller, even
when the campaign needs fewer of its landings (the run keeps the first ``landings``).  A **shard** is a
contiguous run of whole blocks and one Ray task.  So every landing is computed in the same batch, at
the same position, whichever sharding is used (the controllers' array math and NumPy's SIMD loops can
round an element differently at another position in another batch): the per-landing results of a run
do not depend on the shard count, bit for bit, and landing ``j``'s depend only on
``(env, controller, seed, block_size, j)`` (on workers with the same CPU and builds).

Each block is :func:`baselines.controller.rollout` of the benchmark's controller, designed as the
benchmark designs it (:func:`baselines.controller.make_controller` with the calibration of the
environment's :class:`baselines.benchmark.EnvBench` for a suite whose ranges are the distribution's
support box), on the environment built with those ranges, every member's conditions pinned by
:class:`PinnedConditions`.  The controller is designed on the environment's nominal config for a
``-v0``, and on its ``-v0``'s default config for a later version (``DropTest-v1``: the laboratory drop),
as the benchmark's in-service suites do (``Suite.design_config``).

Landing ``j`` also has its own reset seed, ``seed·2³² + j``, from which its episode draws whatever the
conditions do not pin (``DropTest-v1``'s sensor noise key and biases): the same landing gets the same
sensors in any block size, shard or campaign.

Ray: each shard is a task (``num_cpus=cpus_per_task``, ``memory=`` a block's recorded trajectories,
``max_retries``, ``retry_exceptions=True``), so a task that raises or whose worker dies is run again, and its
blocks are kept once, by block index; a task that fails for good cancels the others.  Without ``address``
(and no ``RAY_ADDRESS``) :func:`run` starts a local Ray on this machine's cores and shuts it down at the end;
with one it connects to that cluster; if Ray is already initialized in the process it uses that and leaves
it running (:func:`baselines._ray.session`).  Ray is imported only inside :func:`execute`; :func:`plan` checks
the arguments before it (a bad one fails before any landing is simulated).
"""

import contextlib
import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from baselines import _ray
from baselines._ray import ClusterTooSmall
from baselines.campaign.distribution import FleetDistribution, distribution_for
from baselines.controller import make_controller, rollout
from gear_env import registry
from gear_env.params._checks import count, positive

__all__ = [
    "BLOCK_SIZE",
    "IN_SERVICE_METRICS",
    "METRICS",
    "CampaignJob",
    "CampaignPlan",
    "FailOnce",
    "PinnedConditions",
    "execute",
    "plan",
    "run",
    "simulate_block",
]

#: Landings per block (divides 10⁴, 10⁵ and 10⁶).
BLOCK_SIZE = 4000

#: The per-landing figures kept from each landing's ``info["metrics"]`` (``bottomed``, ``bounced``: flags).
METRICS = (
    "peak_ground_force_W",
    "peak_ground_force",
    "peak_strut_force_W",
    "max_stroke",
    "bottomed",
    "bounced",
)
#: The in-service figures kept too where the environment reports them (``DropTest-v1``).
IN_SERVICE_METRICS = ("peak_drag_force_W", "spin_up_time")
_FLAGS = ("bottomed", "bounced")


class PinnedConditions(gym.vector.VectorWrapper):
    """A native vector environment whose every ``reset`` starts member ``i`` on the episode of ``pins[i]``
    and ``seeds[i]``.

    Member ``i``'s episode is exactly the one a single environment's ``reset(seed=seeds[i],
    options=pins[i])`` gives: the wrapped environment is reset first (its seeding, its ``options``, its
    autoreset bookkeeping), then each member is restarted on the episode ``core.scenario`` builds from a
    generator seeded as that single reset seeds its ``np_random`` (with its validation: an unknown knob or
    an invalid value raises ``ValueError`` naming it), all started by ``core.reset_members`` in one kernel
    call.  (One ``reset(options=...)`` with a ``reset_mask`` per member does the same, 4,000 kernel calls
    a block: more than a second.)  The pins cover every randomized knob of the environment, so what its
    ranges draw is overwritten; what the pins do not set and the episode draws (``DropTest-v1``'s sensor
    noise key and biases) comes from ``seeds[i]``.  Members restarted later by autoreset draw from the
    environment's own generators as usual (:func:`baselines.controller.rollout` counts only first episodes).
    """

    def __init__(self, env, pins: list[dict], seeds: list[int]):
        super().__init__(env)
        core = env.unwrapped.core
        for name, values in (("pins", pins), ("seeds", seeds)):
            if len(values) != core.num_members:
                raise ValueError(f"{name} must have one entry per member ({core.num_members}), got {len(values)}")
        ranged = [knob for knob, bounds in core.ranges.items() if bounds is not None]
        unpinned = sorted(knob for knob in ranged if any(knob not in pin for pin in pins))
        if unpinned:
            raise ValueError(f"pins must set every randomized knob; missing {unpinned}")
        self.pins = list(pins)
        self.seeds = [int(s) for s in seeds]

    def reset(self, *, seed=None, options=None):
        _, info = self.env.reset(seed=seed, options=options)
        core = self.env.unwrapped.core
        base = dict(options or {})
        base.pop("reset_mask", None)
        pinned = zip(self.seeds, self.pins, strict=True)
        episodes = [core.scenario(seeding.np_random(s)[0], {**base, **pin}) for s, pin in pinned]
        core.reset_members(core.all_members, episodes)
        info = dict(info)
        for k, key in enumerate(core.INFO_KEYS):
            info[key] = core.sensed[:, k].copy()
        return core.obs.copy(), info


@dataclass(frozen=True)
class FailOnce:
    """Test hook: the first attempt of each listed block fails, its retry runs normally.

    A block's first attempt creates ``directory/block-<b>`` (exclusively), then raises ``RuntimeError``
    (a block of ``raise_blocks``) or kills its worker process with ``os._exit`` (``exit_blocks``); an
    attempt that finds the file runs.  ``directory`` must be shared by the workers (a local Ray).
    """

    directory: str
    raise_blocks: tuple = ()
    exit_blocks: tuple = ()

    def check(self, block: int) -> None:
        if block not in self.raise_blocks and block not in self.exit_blocks:
            return
        try:
            handle = os.open(Path(self.directory) / f"block-{block}", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.close(handle)
        if block in self.exit_blocks:
            os._exit(1)
        raise RuntimeError(f"injected failure of block {block} (first attempt)")


@dataclass(frozen=True)
class CampaignJob:
    """What every task needs: the environment, controller, distribution, seed and block size."""

    env: str
    controller: str
    distribution: FleetDistribution
    seed: int
    block_size: int
    cpus_per_task: float = 1.0
    fail_once: FailOnce | None = None
    ranges: dict = field(default_factory=dict)
    env_kwargs: dict = field(default_factory=dict)

    @classmethod
    def build(cls, env, controller, distribution, seed, block_size, cpus_per_task=1.0, fail_once=None, env_kwargs=None):
        """A validated job: the distribution's knobs must be knobs of ``env`` with a range keyword; ``env_kwargs``
        must not set any range keyword (the distribution draws its knobs; every other knob keeps its value, as
        the pins must cover every randomized knob) nor ``num_envs``, ``record_metrics``."""
        if not isinstance(distribution, FleetDistribution):
            raise ValueError(f"distribution must be a FleetDistribution, got {distribution!r}")
        env_spec = registry.spec(env)
        keywords = env_spec.env_class.Simulator.KNOB_RANGES
        unknown = [k for k in distribution.knobs if k not in keywords]
        if unknown:
            raise ValueError(f"distribution knob(s) {unknown} are not knobs of {env}; known: {', '.join(keywords)}")
        ranges = {keywords[c.knob]: c.support for c in distribution.conditions}
        if env_kwargs is not None and not isinstance(env_kwargs, Mapping):
            raise ValueError(f"env_kwargs must be None or a dict of the environment's arguments, got {env_kwargs!r}")
        env_kwargs = dict(env_kwargs or {})
        clash = sorted(set(env_kwargs) & set(ranges) | set(env_kwargs) & {"num_envs", "record_metrics"})
        if clash:
            raise ValueError(f"env_kwargs must not set {clash}: the campaign sets them")
        # Such a knob would be randomized but not pinned: PinnedConditions would refuse it in every task.
        undrawn = sorted(set(env_kwargs) & set(keywords.values()))
        if undrawn:
            raise ValueError(
                f"env_kwargs must not set {undrawn}: range keyword(s) of knobs the distribution does not draw "
                "(add a Condition for the knob to the distribution instead)"
            )
        return cls(
            env_spec.id, controller, distribution, seed, block_size, cpus_per_task, fail_once, ranges, env_kwargs
        )

    def suite(self):
        """The benchmark suite of the campaign: the nominal config (the environment's default, or
        ``env_kwargs["config"]``) with the distribution's support box as its ranges, the controller designed
        on it for a ``-v0`` and on the ``-v0``'s default config for a later version."""
        from baselines.benchmark import Suite

        env_spec = registry.spec(self.env)
        config = self.env_kwargs.get("config") or env_spec.default_config
        design = None if env_spec.version == 0 else registry.ENVS[env_spec.name].default_config
        return Suite(
            "campaign",
            config,
            num_envs=self.block_size,
            ranges=dict(self.ranges),
            env_id=env_spec.id,
            design_config=design,
        )

    def design(self):
        """The controller, as the benchmark designs it (``make_controller`` with the bench's calibration)."""
        from baselines.benchmark import ENVS
        from baselines.controller import AGENT_LOADERS, AGENT_PREFIX, load_plugins

        if self.controller.startswith(AGENT_PREFIX) and self.controller[len(AGENT_PREFIX) :] not in AGENT_LOADERS:
            load_plugins()  # a Ray worker has not run the command line's load_plugins()
        env_spec = registry.spec(self.env)
        if env_spec.name not in ENVS:
            raise KeyError(f"the benchmark has no entry for {env_spec.name!r}; known: {', '.join(ENVS)}")
        suite = self.suite()
        return make_controller(env_spec.name, self.controller, suite.design, **ENVS[env_spec.name].calibration(suite))


def simulate_block(job: CampaignJob, block: int) -> dict:
    """Block ``block``'s landings: ``{"landing": indices, knob: SI values, metric: values}``, ``(block_size,)``
    arrays in landing order (the indices are the block's own, so that the assembled run shows each landing once)."""
    if job.fail_once is not None:
        job.fail_once.check(block)
    n = job.block_size
    drawn = job.distribution.draw(job.seed, block, n)
    env = gym.make_vec(
        job.env,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        record_metrics=True,
        **job.ranges,
        **job.env_kwargs,
    )
    try:
        core = env.unwrapped.core
        si = {knob: values * core.knob_unit(knob) for knob, values in drawn.items()}
        pins = [{knob: float(si[knob][i]) for knob in si} for i in range(n)]
        controller = job.design()
        first = block * n
        seeds = [int(job.seed) * 2**32 + first + i for i in range(n)]  # per landing (module docstring)
        metrics, _ = rollout(PinnedConditions(env, pins, seeds), controller, seed=seeds)
    finally:
        env.close()
    columns = {"landing": np.arange(first, first + n, dtype=np.int64), **si}
    for key in METRICS + tuple(k for k in IN_SERVICE_METRICS if k in metrics[0]):
        dtype = np.bool_ if key in _FLAGS else np.float64
        columns[key] = np.array([m[key] for m in metrics], dtype=dtype)
    return columns


def simulate_shard(job: CampaignJob, blocks: tuple) -> dict:
    """``{block: simulate_block(job, block)}`` for a shard's blocks, numba's threads limited to the task's CPUs."""
    _ray.limit_numba_threads(job.cpus_per_task)
    return {int(block): simulate_block(job, int(block)) for block in blocks}


@dataclass(frozen=True)
class CampaignPlan:
    """A validated campaign (:func:`plan`): its job, its blocks grouped into shards, and its counts."""

    job: CampaignJob
    landings: int
    blocks: int
    groups: tuple
    max_retries: int
    #: Bytes of one block's recorded trajectories, what a task holds at once: the memory it asks Ray for.
    block_memory: int


def plan(
    controller: str = "force_tracking",
    landings: int = 1_000_000,
    env: str = "gear_env/DropTest-v0",
    shards: int | None = None,
    seed: int = 0,
    block_size: int = BLOCK_SIZE,
    cpus_per_task: float = 1.0,
    max_retries: int = 3,
    distribution: FleetDistribution | None = None,
    env_kwargs: dict | None = None,
    fail_once: FailOnce | None = None,
) -> CampaignPlan:
    """Check a campaign's arguments (those of :func:`run` but ``address`` and ``progress``) before any work.

    The controller is designed and a one-member environment built with ``env_kwargs``, so that an unknown
    controller or keyword fails here, not in every Ray task after its retries.

    Raises:
        ValueError: an argument out of its range or of the wrong type, naming it; ``KeyError``: an unknown
            controller (:func:`baselines.controller.make_controller`).
    """
    if not isinstance(controller, str):
        raise ValueError(f"controller must be a controller's name, got {controller!r}")
    landings = count("landings", landings)
    seed = count("seed", seed, least=0)
    block_size = count("block_size", block_size)
    max_retries = count("max_retries", max_retries, least=0)
    positive("cpus_per_task", cpus_per_task)
    blocks = math.ceil(landings / block_size)
    shards = blocks if shards is None else count("shards", shards)
    if shards > blocks:
        raise ValueError(f"shards must be at most the number of blocks ({blocks} of {block_size}), got {shards}")
    distribution = distribution_for(registry.spec(env).id) if distribution is None else distribution
    job = CampaignJob.build(
        env, controller, distribution, seed, block_size, float(cpus_per_task), fail_once, env_kwargs
    )
    job.design()  # fail here, not in every task, on an unknown controller
    probe = registry.spec(job.env).probe(**job.ranges, **job.env_kwargs)
    block_memory = probe.unwrapped.core.trajectory[:, 0].nbytes * block_size
    probe.close()
    groups = tuple(tuple(int(b) for b in group) for group in np.array_split(np.arange(blocks), shards))
    return CampaignPlan(job, landings, blocks, groups, max_retries, block_memory)


def run(
    controller: str = "force_tracking",
    landings: int = 1_000_000,
    env: str = "gear_env/DropTest-v0",
    shards: int | None = None,
    seed: int = 0,
    address: str | None = None,
    block_size: int = BLOCK_SIZE,
    cpus_per_task: float = 1.0,
    max_retries: int = 3,
    progress: bool = True,
    distribution: FleetDistribution | None = None,
    env_kwargs: dict | None = None,
    fail_once: FailOnce | None = None,
) -> dict:
    """Simulate ``landings`` landings on Ray; returns ``{"per_landing", "info"}``: :func:`execute` of
    :func:`plan`.

    Args:
        controller: a controller name of the environment (``make_controller``).
        landings: how many landings.
        env: the environment's registered id.
        shards: Ray tasks, each a contiguous run of whole blocks (default: one per block).
        seed: the campaign's seed (non-negative).
        address: a Ray cluster to connect to (default: ``RAY_ADDRESS``, else a local Ray).
        block_size: landings per block (the unit of simulation; changing it changes the figures). A task
            holds one block's recorded trajectories (about 60 kB a landing for ``DropTest-v0``) and asks Ray for
            that much memory, which must fit in a node's Ray memory; a node runs as many tasks at once as its
            CPUs and its Ray memory allow.
        cpus_per_task: the CPUs each task asks Ray for (and numba's threads in it); at most the largest node's
            (a task runs on one node).
        max_retries: Ray's retries of a failed task.
        progress: a progress bar over blocks.
        distribution: the touchdown conditions (default: :func:`distribution_for` ``(env)``).
        env_kwargs: more keyword arguments of the environment (``config``: the nominal config, which the
            controller is designed on; the tests shorten episodes with ``max_episode_steps``).
        fail_once: a :class:`FailOnce` test hook.

    ``per_landing`` is ``{"landing": indices, knob: SI values..., metric: values...}`` in landing order, each
    block's columns as its task returned them; ``info`` has the blocks, shards, wall time and Ray's address
    (``"local"`` for a local Ray started by the run, else the GCS address of the cluster it ran on) and CPUs.
    """
    campaign = plan(
        controller,
        landings,
        env,
        shards,
        seed,
        block_size,
        cpus_per_task,
        max_retries,
        distribution,
        env_kwargs,
        fail_once,
    )
    return execute(campaign, address, progress)


def execute(campaign: CampaignPlan, address: str | None = None, progress: bool = True) -> dict:
    """Run a :func:`plan` on Ray (see :func:`run`).

    Raises:
        ValueError: ``address`` is not a string (or ``None``).
        ClusterTooSmall: the plan's ``cpus_per_task`` is more than the largest alive node's CPUs, or a block's
            recorded trajectories (the memory a task asks for) more than the Ray memory of every node with
            those CPUs: no task could ever start (Ray places a task on one node).
    """
    from tqdm.auto import tqdm

    if address is not None and not isinstance(address, str):
        raise ValueError(f"address must be None or a Ray address such as 'ray://host:10001', got {address!r}")
    job, blocks = campaign.job, campaign.blocks
    start = time.perf_counter()
    results = {}
    with _ray.session(address) as (ray, where):
        wide = _ray.check_cpus(ray, "cpus_per_task", job.cpus_per_task, "task")
        largest = max((node.get("memory", 0.0) for node in wide), default=0.0)
        if campaign.block_memory > largest:
            raise ClusterTooSmall(
                f"a block of {job.block_size} landings records {campaign.block_memory / 1e9:.3g} GB of trajectories, "
                f"more than the {largest / 1e9:.3g} GB of Ray memory of the cluster's largest node with at "
                f"least {job.cpus_per_task:g} CPUs: lower block_size"
            )
        # memory=: a node runs as many tasks at once as its Ray memory holds blocks, not one per CPU regardless.
        task = ray.remote(
            num_cpus=job.cpus_per_task,
            memory=campaign.block_memory,
            max_retries=campaign.max_retries,
            retry_exceptions=True,
        )(simulate_shard)
        shared = ray.put(job)
        pending = []
        try:
            for group in campaign.groups:  # one by one: an interrupt while submitting cancels those submitted
                pending.append(task.remote(shared, group))
            with tqdm(total=blocks, desc="campaign", unit="block", disable=not progress) as bar:
                while pending:
                    done, pending = ray.wait(pending, num_returns=1)
                    for block, columns in ray.get(done[0]).items():
                        if block in results:
                            raise RuntimeError(f"block {block} returned twice")
                        results[block] = columns
                        bar.update(1)
        except BaseException:
            # A Ray the caller started outlives this call: its other tasks would run on for nothing.
            for ref in pending:
                with contextlib.suppress(Exception):  # a failed cancel must not hide the error being raised
                    ray.cancel(ref, force=True)
            raise
        cluster = {"address": where, "cpus": ray.cluster_resources().get("CPU")}
    wall = time.perf_counter() - start
    if sorted(results) != list(range(blocks)):
        raise RuntimeError(f"blocks missing from the results: {sorted(set(range(blocks)) - set(results))}")
    per_landing = {
        key: np.concatenate([results[b][key] for b in range(blocks)])[: campaign.landings] for key in results[0]
    }
    info = {
        "landings": campaign.landings,
        "controller": job.controller,
        "env": job.env,
        "seed": job.seed,
        "block_size": job.block_size,
        "blocks": blocks,
        "simulated_landings": blocks * job.block_size,
        "shards": len(campaign.groups),
        "cpus_per_task": job.cpus_per_task,
        "max_retries": campaign.max_retries,
        "ray": cluster,
        "wall_time_s": wall,
        "distribution": job.distribution,
    }
    return {"per_landing": per_landing, "info": info}
