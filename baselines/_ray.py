"""Ray for the campaign (:mod:`baselines.campaign.runner`) and the training sweeps (:mod:`agents.sweep`): one
way to start or reuse it, to check that a task fits the cluster, and to limit numba's threads in a task.

Ray is imported inside the functions only: importing this module does not import it.
"""

import contextlib
import os

__all__ = ["ClusterTooSmall", "check_cpus", "limit_numba_threads", "node_resources", "session"]


class ClusterTooSmall(ValueError):
    """The cluster cannot run a task (or trial): no alive node has the resources it asks for.

    Ray places a task on one node and keeps one that no node can hold pending for ever, so the caller raises
    this before submitting anything.
    """


@contextlib.contextmanager
def session(address=None):
    """Ray initialized for the ``with`` block: ``(ray, where)``, ``where`` the address to record.

    Ray already initialized in this process is used and left running (``where``: its GCS address).  Otherwise
    ``address`` (or ``RAY_ADDRESS``) is connected to and a new local Ray is started without one
    (``address="local"``: not a Ray that ``ray start`` left on this machine, which a bare ``init()`` would join;
    no dashboard; ``where``: ``"local"``), and either is shut down at the end of the block.
    """
    import ray

    address = address or os.environ.get("RAY_ADDRESS") or None
    started = not ray.is_initialized()
    if started and address is None:
        # The commands print their own progress: Ray's start-up lines at INFO would only interleave with it.
        ray.init(address="local", include_dashboard=False, logging_level="warning")
    elif started:
        ray.init(address=address)
    try:
        # A local Ray's GCS address names a session gone after shutdown; any other is the cluster's.
        yield ray, "local" if started and address is None else ray.get_runtime_context().gcs_address
    finally:
        if started:
            ray.shutdown()


def node_resources(ray) -> list[dict]:
    """The resources (``{"CPU": …, "memory": bytes, …}``) of each alive node of the cluster."""
    return [node["Resources"] for node in ray.nodes() if node["Alive"]]


def check_cpus(ray, name: str, cpus: float, unit: str) -> list[dict]:
    """The alive nodes' resources (:func:`node_resources`) with at least ``cpus`` CPUs.

    Raises:
        ClusterTooSmall: no alive node has ``cpus`` CPUs, naming ``name`` (the argument) and the largest node:
            a ``unit`` (``"task"``, ``"trial"``) runs on one node, however many CPUs the cluster has in all.
    """
    nodes = node_resources(ray)
    largest = max((node.get("CPU", 0.0) for node in nodes), default=0.0)
    if cpus > largest:
        raise ClusterTooSmall(
            f"{name} {cpus:g} is more than the cluster's largest node has ({largest:g} CPUs): "
            f"no {unit} could start (a {unit} runs on one node)"
        )
    return [node for node in nodes if node.get("CPU", 0.0) >= cpus]


def limit_numba_threads(cpus=None) -> int:
    """Run numba's threaded kernels on ``cpus`` threads (default: the CPUs Ray gave this worker), not on all the
    node's cores, and return that count (at least 1, at most numba's pool).

    Ray sets ``OMP_NUM_THREADS`` to a worker's CPUs, but numba's thread count is its own
    (``numba.set_num_threads``, per calling thread: call it in the thread that simulates).
    """
    import numba

    if cpus is None:
        import ray

        cpus = ray.get_runtime_context().get_assigned_resources().get("CPU", 1)
    threads = max(1, min(int(cpus), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(threads)
    return threads
