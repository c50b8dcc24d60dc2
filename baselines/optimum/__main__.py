"""``python -m baselines.optimum``: regenerate the per-drop optima (``baselines/optimum/optima.json``).

Options: ``--suites a,b`` (default every DropTest suite; the file's other suites are kept), ``--out FILE``,
``--knots K`` (default 40), ``--workers N`` (processes solving the drops), ``--check`` (the convergence check
on the chosen drops of the suites run), ``--quick`` (the Monte-Carlo suites' first 8 drops, written to
``optima_quick.json`` unless ``--out``: a smoke run, not the shipped figures), ``--drops N`` (Monte-Carlo
drops), ``--report DIR`` (write the docs' Markdown tables of the data file into ``DIR`` and solve nothing). The
file is saved after every drop; a suite left unfinished (``"complete": false``) resumes. Prints
one row per drop (suite, drop, best controller and its peak, the optimum, the gain over the controller) and
the wall time.
"""

import argparse
import json
import subprocess
import sys
import time
from functools import partial
from pathlib import Path

import gear_env
from baselines.benchmark.drop_test import SUITES
from baselines.optimum.data import DATA_FILE, SUBSET_SIZE
from baselines.optimum.generate import DEFAULT_KNOTS, convergence, optimize_suite
from baselines.optimum.report import write_reports
from gear_env._argparse import positive_int

QUICK_SIZE = 8
#: The repository, for naming the data file in a report.
ROOT = Path(__file__).resolve().parents[2]


def _commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent)
    except OSError:
        return None
    return out.stdout.strip() or None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.optimum", description=__doc__.splitlines()[0])
    parser.add_argument("--suites", help="comma-separated suite names (default: every DropTest suite)")
    parser.add_argument("--out", type=Path, help=f"the data file (default {DATA_FILE})")
    parser.add_argument("--knots", type=positive_int, default=DEFAULT_KNOTS, help="knots of the schedule")
    parser.add_argument("--workers", type=positive_int, default=1, help="processes solving the drops (default 1)")
    parser.add_argument("--check", action="store_true", help="run the convergence check")
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_SIZE} Monte-Carlo drops (a smoke run)")
    parser.add_argument(
        "--drops", type=positive_int, help=f"Monte-Carlo drops (default {SUBSET_SIZE}, {QUICK_SIZE} --quick)"
    )
    parser.add_argument("--report", type=Path, help="write the data file's Markdown tables into this directory")
    args = parser.parse_args(argv)
    out = args.out or (Path("optima_quick.json") if args.quick else DATA_FILE)
    if args.report:
        source = out.resolve().relative_to(ROOT) if out.resolve().is_relative_to(ROOT) else out
        for path in write_reports(json.loads(out.read_text()), args.report, source.as_posix()):
            print(f"wrote {path}")
        return 0
    names = args.suites.split(",") if args.suites else [s.name for s in SUITES]
    known = {s.name: s for s in SUITES}
    unknown = [n for n in names if n not in known]
    if unknown:
        parser.error(f"unknown suites {unknown}; choose from {list(known)}")

    command = "python -m baselines.optimum " + " ".join(sys.argv[1:] if argv is None else argv)
    start = time.perf_counter()

    done, checks = {}, []

    def save():
        # After every suite, so that an interrupted run keeps what it finished; read again, so that runs over
        # different suites may share the file.
        data = json.loads(out.read_text()) if out.exists() else {}
        data.setdefault("suites", {}).update(done)
        data["convergence"] = [c for c in data.get("convergence", []) if c["suite"] not in done] + checks
        data.update(command=command, version=gear_env.__version__, commit=_commit(), wall_s=time.perf_counter() - start)
        out.write_text(json.dumps(data, indent=1) + "\n")

    print(f"{'suite':26s} {'drop':>4s}  {'best controller':15s} {'peak W':>7s}  {'optimum':>7s}  {'gain':>8s}  source")
    for name in names:
        size = args.drops or (QUICK_SIZE if args.quick else SUBSET_SIZE)
        size = known[name].num_envs if known[name].num_envs == 1 else size
        earlier = (json.loads(out.read_text()) if out.exists() else {}).get("suites", {}).get(name)
        resume = earlier is not None and not earlier.get("complete", True) and earlier["knots"] == args.knots

        def save_drop(record, name=name):
            done[name] = {**record, "command": command}
            save()

        record, (configs, histories) = optimize_suite(
            name,
            size,
            args.knots,
            args.workers,
            partial(print, flush=True),
            partial_record=earlier if resume else None,
            on_drop=save_drop,
        )
        record["command"] = command
        done[name] = record
        if args.check:
            suite_checks = convergence(name, record, configs, histories)
            checks.extend(suite_checks)
            for c in suite_checks:
                print(
                    f"check {name} drop {c['drop']}: {c['optimum_W']:.5f} W; passive start {c['passive_start_W']:.5f}"
                    f" ({100 * c['starts_difference']:.3f} %), {c['halved_spacing_knots']} knots"
                    f" {c['halved_spacing_W']:.5f} ({100 * c['spacing_difference']:.3f} %)"
                )
        save()
    wall = time.perf_counter() - start
    print(f"wrote {out} in {wall:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
