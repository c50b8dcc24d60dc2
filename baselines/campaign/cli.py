"""The campaign's command line: ``python -m baselines.campaign`` (``gear-env-campaign``)."""

import argparse
import os
from pathlib import Path

from baselines.campaign import report
from baselines.campaign.runner import BLOCK_SIZE, ClusterTooSmall, execute, plan

__all__ = ["main", "parser"]


def parser() -> argparse.ArgumentParser:
    """The command's options."""
    import baselines.campaign

    p = argparse.ArgumentParser(prog="gear-env-campaign", description=baselines.campaign.__doc__.splitlines()[0])
    p.add_argument("--controller", default="force_tracking", help="controller name (default: force_tracking)")
    p.add_argument("--landings", type=int, default=1_000_000, help="landings to simulate (default: 1000000)")
    p.add_argument("--env", default="gear_env/DropTest-v0", help="environment id (default: gear_env/DropTest-v0)")
    p.add_argument("--shards", type=int, help="Ray tasks, each whole blocks (default: one per block)")
    p.add_argument("--seed", type=int, default=0, help="campaign seed (default: 0)")
    p.add_argument("--out", default="results/campaign", help="output directory (default: results/campaign)")
    p.add_argument("--address", help="Ray cluster address (default: RAY_ADDRESS, else a local Ray)")
    p.add_argument("--block-size", type=int, default=BLOCK_SIZE, help=f"landings per block (default: {BLOCK_SIZE})")
    p.add_argument("--cpus-per-task", type=float, default=1.0, help="CPUs per Ray task (default: 1)")
    p.add_argument("--max-retries", type=int, default=3, help="Ray retries of a failed task (default: 3)")
    p.add_argument("--no-plot", action="store_true", help="skip spectrum.png")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv=None) -> int:
    """Run the campaign, write its files and print its table; a bad argument or ``--out`` is a usage error
    before any landing is simulated."""
    from baselines.controller import AGENT_PREFIX, load_plugins

    options = parser()
    args = options.parse_args(argv)
    if args.controller.startswith(AGENT_PREFIX):
        load_plugins()
    # What the recorded command names, in its order; the campaign takes these and how it runs on Ray.
    scenario = {name: getattr(args, name) for name in ("controller", "landings", "env", "shards", "seed")}
    try:
        campaign = plan(
            **scenario, block_size=args.block_size, cpus_per_task=args.cpus_per_task, max_retries=args.max_retries
        )
    except (ValueError, KeyError) as error:
        options.error(error.args[0] if error.args else str(error))
    out = Path(args.out)
    # The directories this run makes, so that a refusal by the cluster leaves none of them behind.
    created = [path for path in (out, *out.parents) if not path.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        options.error(f"--out {args.out}: {error}")
    if not os.access(out, os.W_OK):
        options.error(f"--out {args.out}: not writable")
    try:
        result = execute(campaign, args.address, progress=not args.quiet)
    except ClusterTooSmall as error:
        for path in created:  # innermost first; rmdir leaves a directory something else has written to
            try:
                path.rmdir()
            except OSError:
                break
        options.error(str(error))
    command = report.command_line(
        **scenario, out=args.out, block_size=None if args.block_size == BLOCK_SIZE else args.block_size
    )
    summary, paths = report.write(args.out, result, command, plots=not args.no_plot)
    print(report.format_markdown(summary))
    print(f"wrote {', '.join(str(p) for p in paths)}")
    return 0
