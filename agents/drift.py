"""How far the shipped policies' figures are, here, from those recorded when they were shipped:
``python -m agents.drift [--policy NAME] [--append FILE]``.

A shipped policy's ``train.json`` records its benchmark figures on every laboratory suite (``"benchmark"``,
:mod:`agents.ship`). Rerun on another CPU, or on another of MKL's kernel paths (``MKL_CBWR``), the policy's
float32 actions differ in their last bits and the closed loop moves the figures by a small relative amount
(``docs/reproducibility.md``). This command reruns every laboratory suite at full size (:func:`agents.ship.check`)
and prints, per policy, the largest relative difference and where it is. With ``--append FILE`` it adds one
Markdown row per policy to ``FILE`` (a table with its header if the file is new), naming the CPU and the kernel
path it ran on, so that one table collects the runs under several paths::

    python -m agents.drift --append docs/results/reproducibility/amd-epyc.md
    MKL_CBWR=COMPATIBLE python -m agents.drift --append docs/results/reproducibility/amd-epyc.md

``tests/test_agents_shipped.py`` holds each difference within the tolerance of ``tests/tolerances.py``.
"""

import argparse
import math
import os
import sys
import tempfile
from pathlib import Path

#: The environment variables that choose a kernel path, as the rows name them (unset: the default).
KERNEL_PATH_VARIABLES = ("MKL_CBWR", "ATEN_CPU_CAPABILITY", "NUMBA_CPU_NAME")

HEADER = (
    "| policy | CPU | kernel path | largest relative difference | where | now | recorded |\n"
    "|---|---|---|--:|---|--:|--:|\n"
)


def differences(figures: dict, recorded: dict, suites) -> list[tuple[float, str, str, float, float]]:
    """``(relative difference, suite, figure, now, recorded)`` of every recorded figure of ``suites``, largest first.

    ``figures`` and ``recorded`` are ``{suite: {figure: value}}`` (:func:`agents.ship.check`'s ``"figures"`` and
    the ``train.json``'s ``"benchmark"``). A figure recorded as 0 must come back as 0 (else the difference is
    infinite), as ``numpy.testing.assert_allclose`` with no absolute tolerance has it; two NaNs agree.

    Raises:
        KeyError: a suite or figure recorded but not measured now (or the reverse): the two cover the same ones.
    """
    rows = []
    for suite in suites:
        now, then = figures[suite], recorded[suite]
        if set(now) != set(then):
            raise KeyError(f"{suite}: figures {sorted(now)} now, {sorted(then)} recorded")
        for key, value in now.items():
            old = then[key]
            if value == old or (math.isnan(value) and math.isnan(old)):
                difference = 0.0
            else:
                difference = abs(value - old) / abs(old) if old else math.inf
            rows.append((difference, suite, key, value, old))
    # A NaN on one side only first (it compares with nothing), then the largest; ties keep the suites' order.
    return sorted(rows, key=lambda row: (not math.isnan(row[0]), -row[0] if not math.isnan(row[0]) else 0.0))


def policy_differences(source) -> list[tuple[float, str, str, float, float]]:
    """:func:`differences` of a shipped policy (directory or name) rerun now on its laboratory suites."""
    import agents
    from agents.ship import check
    from baselines.benchmark import ENVS

    policy = agents.load(source)
    laboratory = [suite.name for suite in ENVS[policy.env_name].suites if suite.env_id is None]
    with tempfile.TemporaryDirectory() as out:  # check runs every suite; its targets are not read here
        result = check(source, quick=False, out=out, policy=policy)
    return differences(result["figures"], policy.meta["benchmark"], laboratory)


def kernel_path() -> str:
    """The kernel-path variables set in this process (``default`` if none)."""
    chosen = [f"{name}={os.environ[name]}" for name in KERNEL_PATH_VARIABLES if os.environ.get(name)]
    return " ".join(chosen) or "default"


def markdown_row(name: str, cpu: str, path: str, largest: tuple) -> str:
    """One row of the table: a policy's largest difference and where it is."""
    difference, suite, key, now, recorded = largest
    if difference == 0.0:  # bit for bit: no figure to point at
        return f"| `{name}` | {cpu} | `{path}` | 0 | every figure | | |\n"
    return f"| `{name}` | {cpu} | `{path}` | {difference:.2g} | `{suite}` {key} | {now:.6g} | {recorded:.6g} |\n"


def main(argv=None) -> int:
    import agents
    from gear_env.speed import cpu_model

    parser = argparse.ArgumentParser(prog="python -m agents.drift", description=__doc__.splitlines()[0])
    parser.add_argument("--policy", action="append", help="a shipped policy's name (default: every shipped one)")
    parser.add_argument("--append", type=Path, metavar="FILE", help="add the rows to this Markdown table")
    args = parser.parse_args(argv)
    shipped = {path.name: path for path in agents.shipped_policies()}
    names = args.policy or sorted(shipped)
    unknown = [name for name in names if name not in shipped]
    if unknown:
        parser.error(f"not a shipped policy: {', '.join(unknown)} (shipped: {', '.join(sorted(shipped))})")
    import torch

    # One thread, as the figures were recorded and the tests compare them: the thread count can change the bits.
    torch.set_num_threads(1)
    cpu, path = cpu_model(), kernel_path()
    rows = []
    for name in names:
        largest = policy_differences(shipped[name])[0]
        difference, suite, key, now, recorded = largest
        where = "every figure equal" if difference == 0.0 else f"{suite} {key}: {now!r}, recorded {recorded!r}"
        print(f"{name}: largest relative difference {difference:.3g} ({where})")
        rows.append(markdown_row(name, cpu, path, largest))
    if args.append is not None:
        new = not args.append.exists()
        args.append.parent.mkdir(parents=True, exist_ok=True)
        with args.append.open("a") as table:
            table.write((HEADER if new else "") + "".join(rows))
        print(f"appended to {args.append}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
