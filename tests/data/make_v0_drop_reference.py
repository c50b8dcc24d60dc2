"""Record the v0 drop-test figures that the in-service physics (MODEL.md section 8) must leave unchanged.

Run from the repository root, on the v0 code (before issue 14's physics landed)::

    .venv/bin/python tests/data/make_v0_drop_reference.py

It writes ``tests/data/v0_drop_reference.json``: for each case below, every metric of the simulation, every
series at the sample indices :data:`SAMPLES`, and a SHA-256 digest of every whole series (:func:`digest`,
bit-identity), as JSON floats (Python's shortest round-trip repr, so the file holds
the float64 values exactly).  ``tests/test_in_service_drop.py`` recomputes the same cases with the current code and
compares them at 1e-12 relative and the digests bit for bit on the CPU that recorded them, where any larger
difference is a change of v0's arithmetic; on another CPU, round-off differs and the figures are compared within
the measured cross-CPU spread (``tests/tolerances.py``, ``docs/reproducibility.md``), and the digests bit for bit
where ``record_cpu_digests.py`` recorded that CPU's own.

The cases (:func:`cases`) cover every v0 path of the drop-test core: the three passive presets, a semi-active
state-feedback schedule through the valve lag, a free fall onto the ground, the smallest and largest fixed
orifices (stability sub-steps; bottoming on the end stop), single friction with a damped tire, and the strut's own
lumped-mass and constant-velocity conditions.
"""

import hashlib
import json
import platform
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from gear_env import DropParams, StrutParams, presets, simulate, units

OUT = Path(__file__).with_name("v0_drop_reference.json")

#: Sample indices of the drop trajectories (1 ms steps): touchdown, the first compression, the rebound, the end.
SAMPLES = (0, 1, 5, 10, 20, 35, 50, 75, 100, 150, 200, 300, 500, 750, 1000, 1500)
#: Sample indices of the lumped-mass (3 ms steps) and constant-velocity (200 points) trajectories.
LUMPED_SAMPLES = (0, 1, 5, 10, 20, 40, 80, 160, 320, 640, 1000)
CONSTANT_VELOCITY_SAMPLES = (0, 1, 10, 50, 100, 150, 199)

NOMINAL = presets.F15_DROP_TEST


def _schedule(t, state):
    """A semi-active law of the state: open with the stroke, close as the ground force rises (deterministic)."""
    strut = NOMINAL.strut
    weight = NOMINAL.drop.weight
    opening = np.clip(state["stroke"] / strut.max_stroke, 0.0, 1.0)
    closing = np.clip(state["ground_force"] / (3.0 * weight), 0.0, 1.0)
    return strut.orifice_area * (0.6 + 2.5 * opening - 0.4 * closing) + 1e-6 * np.sin(40.0 * t)


def cases():
    """``name -> (kind, callable returning a Trajectory, sample indices)``."""
    single_damped = replace(
        NOMINAL,
        strut=StrutParams(friction_model="single"),
        tire=replace(NOMINAL.tire, damping=2000.0),
        drop=DropParams(drop_height=units.from_in(6.0)),
    )
    free_fall = replace(NOMINAL, drop=DropParams(sink_rate=0.0, drop_height=units.from_in(18.65)))
    lumped_mass = units.from_lb(10_000.0)
    sink = units.from_ft_per_s(10.0)
    gas_only = StrutParams(orifice_area=1.0, friction_coefficient=0.0, max_stroke=units.from_in(20.0))
    return {
        "F15_DROP_TEST": ("drop", lambda: simulate.drop_test(NOMINAL), SAMPLES),
        "FAR25_LIMIT_DROP": ("drop", lambda: simulate.drop_test(presets.FAR25_LIMIT_DROP), SAMPLES),
        "FAR25_RESERVE_DROP": ("drop", lambda: simulate.drop_test(presets.FAR25_RESERVE_DROP), SAMPLES),
        "semi_active_schedule": ("drop", lambda: simulate.drop_test(NOMINAL, orifice=_schedule), SAMPLES),
        "free_fall_18.65in": ("drop", lambda: simulate.drop_test(free_fall), SAMPLES),
        "smallest_orifice": (
            "drop",
            lambda: simulate.drop_test(NOMINAL, orifice=NOMINAL.strut.orifice_area_min),
            SAMPLES,
        ),
        "largest_orifice_bottoming": (
            "drop",
            lambda: simulate.drop_test(NOMINAL, orifice=NOMINAL.strut.orifice_area_max),
            SAMPLES,
        ),
        "single_friction_damped_tire_6in": ("drop", lambda: simulate.drop_test(single_damped), SAMPLES),
        "lumped_mass_dual": ("lumped", lambda: simulate.lumped_mass(StrutParams(), lumped_mass, sink), LUMPED_SAMPLES),
        "lumped_mass_gas_only_lift": (
            "lumped",
            lambda: simulate.lumped_mass(gas_only, lumped_mass, sink, lift_ratio=1.0, duration=1.0),
            tuple(i for i in LUMPED_SAMPLES if i <= 333),
        ),
        "constant_velocity_10in_s": (
            "constant_velocity",
            lambda: simulate.constant_velocity(StrutParams(), units.from_in_per_s(10.0)),
            CONSTANT_VELOCITY_SAMPLES,
        ),
        "constant_velocity_50in_s_single": (
            "constant_velocity",
            lambda: simulate.constant_velocity(StrutParams(friction_model="single"), units.from_in_per_s(50.0)),
            CONSTANT_VELOCITY_SAMPLES,
        ),
    }


def _jsonable(value):
    if isinstance(value, bool | np.bool_):
        return bool(value)
    value = float(value)
    return value if np.isfinite(value) else repr(value)  # NaN settling times as "nan"


def digest(run, names) -> str:
    """SHA-256 of the float64 bytes of the series ``names`` over the whole trajectory, in that order."""
    h = hashlib.sha256()
    for name in names:
        h.update(np.ascontiguousarray(run.series[name], dtype=np.float64).tobytes())
    return h.hexdigest()


def record(run, samples) -> dict:
    """The metrics and the sampled series of one trajectory (the keys the v0 code had), and the digest of all of it."""
    index = list(samples)
    return {
        "metrics": {name: _jsonable(value) for name, value in run.metrics.items()},
        "digest": digest(run, list(run.series)),
        "samples": index,
        "time": [float(t) for t in run.time[index]],
        "series": {name: [float(v) for v in np.asarray(values)[index]] for name, values in run.series.items()},
    }


def main() -> None:
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False).stdout.strip()
    data = {
        "about": "v0 drop-test figures recorded before the in-service physics (issue 14); "
        "made by tests/data/make_v0_drop_reference.py",
        "commit": commit,
        "machine": f"{platform.machine()} {platform.processor()} python {sys.version.split()[0]}",
        "cases": {},
    }
    for name, (kind, make, samples) in cases().items():
        data["cases"][name] = {"kind": kind, **record(make(), samples)}
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({len(data['cases'])} cases)")


if __name__ == "__main__":
    main()
