"""Record this CPU's digests of the v0 references, so that v0 is checked bit for bit here too.

Run from the repository root, on a CPU other than the one that recorded the references, once the v0 tests pass
on it (its figures within the cross-CPU spread of the recorded ones)::

    .venv/bin/python tests/data/record_cpu_digests.py

The v0 references (``v0_drop_reference.json``, ``v0_retraction_reference.json``) hold SHA-256 digests of whole
series made on the CPU that recorded them (``tests/tolerances.py``'s ``REFERENCE_CPU``), where the tests compare
them bit for bit.  Round-off moves with the CPU, so on another one the figures are compared only within the
measured cross-CPU spread, and a change of v0's arithmetic below it would pass there.  This script adds, under
this CPU's :func:`tolerances.cpu_kind`, the digests of the same cases as the current code gives them on it (over
the series, and for episodes the ``info`` keys, that the references recorded), with the commit they were made at,
to ``v0_cpu_digests.json``; the tests then compare them bit for bit on this CPU as well.  The references
themselves are not touched.
"""

import datetime
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

DATA = Path(__file__).parent
OUT = DATA / "v0_cpu_digests.json"


def _module(name):
    spec = importlib.util.spec_from_file_location(name, DATA / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def drop_digests() -> dict:
    """``case -> digest`` of the drop reference's cases, over the series it recorded."""
    maker, reference = _module("make_v0_drop_reference"), json.loads((DATA / "v0_drop_reference.json").read_text())
    cases = maker.cases()
    return {
        name: maker.digest(cases[name][1](), list(recorded["series"])) for name, recorded in reference["cases"].items()
    }


def retraction_digests() -> tuple[dict, dict]:
    """``(case -> digest, episode -> digest)`` of the retraction reference, over the series and info it recorded."""
    maker = _module("make_v0_retraction_reference")
    reference = json.loads((DATA / "v0_retraction_reference.json").read_text())
    cases = {name: maker.case_digest(name, recorded) for name, recorded in reference["cases"].items()}
    episodes = {name: maker.episode_digest(name, recorded) for name, recorded in reference["episodes"].items()}
    return cases, episodes


#: The tests of the v0 figures within the cross-CPU spread: this CPU's bits are pinned only where they pass.
FIGURE_TESTS = (
    "tests/test_in_service_drop.py::test_v0_figures_recorded_before_section_8_are_unchanged",
    "tests/test_retraction_v1.py::test_v0_trajectories_are_the_recorded_ones",
    "tests/test_retraction_v1.py::test_v0_episodes_are_the_recorded_ones",
)


def main() -> None:
    sys.path.insert(0, str(DATA.parent))
    from tolerances import REFERENCE_CPU, cpu_kind, on_reference_cpu

    if on_reference_cpu():
        raise SystemExit(f"this is {REFERENCE_CPU}, whose digests are the references' own")
    if subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *FIGURE_TESTS]).returncode:
        raise SystemExit("the v0 figures do not match the references here: no digests recorded")
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False).stdout.strip()
    data = json.loads(OUT.read_text()) if OUT.exists() else {"about": __doc__.splitlines()[0], "cpus": {}}
    retraction, episodes = retraction_digests()
    data["cpus"][cpu_kind()] = {
        "commit": commit,
        "date": datetime.date.today().isoformat(),
        "drop": drop_digests(),
        "retraction": retraction,
        "episodes": episodes,
    }
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT}: the digests of {cpu_kind()}")


if __name__ == "__main__":
    main()
