"""The benchmark's command line: ``python -m baselines.benchmark`` (``gear-env-benchmark``)."""

import argparse

from baselines.benchmark import report
from baselines.benchmark.runner import ENVS, run
from baselines.controller import controller_names, load_plugins
from baselines.targets import format_target

__all__ = ["main"]


def main(argv=None) -> int:
    """Run the benchmark with the shipped agents the ``gear_env.controllers`` plugins register
    (:func:`baselines.controller.load_plugins`), print the leaderboards and the targets."""
    import baselines.benchmark

    parser = argparse.ArgumentParser(prog="gear-env-benchmark", description=baselines.benchmark.__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small Monte-Carlo suite (for tests)")
    parser.add_argument("--out", default="results", help="output directory (default: results/)")
    parser.add_argument("--env", action="append", choices=sorted(ENVS), help="only this environment (repeatable)")
    parser.add_argument("--controllers", help="comma-separated controller names (agent:<algo> allowed)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    args = parser.parse_args(argv)
    controllers = [c.strip() for c in args.controllers.split(",")] if args.controllers else None
    load_plugins()
    for env in args.env or ENVS:  # before any output is made or any controller run
        unknown = [c for c in controllers or () if c not in controller_names(env)]
        if unknown:
            parser.error(f"no controller {', '.join(unknown)} for {env}; known: {', '.join(controller_names(env))}")
    command = report.command_line(args.env, controllers, args.quick, args.out, not args.no_plots)
    result = run(args.env, controllers, args.quick, args.out, plots=not args.no_plots, command=command)
    rows = result["rows"]
    for env in dict.fromkeys(r["env"] for r in rows):
        print(f"\n{env}")
        print(report.format_table([r for r in rows if r["env"] == env], markdown=False))
    if result["targets"]:
        print("\nTargets")
        for target in result["targets"]:
            print(format_target(target))
    for env, suite, name in result["skipped"]:
        print(f"skipped {name} on {env}/{suite}: it reads a wider observation than the suite's environment gives")
    print(f"\nwrote {', '.join(str(f) for f in result['files'])}")
    print(f"total wall time {result['wall_time']:.1f} s")
    return 0
