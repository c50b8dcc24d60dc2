"""How closely a figure must reproduce, by where the reference was computed.

Two kinds of comparison, never mixed (``docs/reproducibility.md``):

* **Within one run** (vector against singles, batch against rows, a zero residual against its base, the
  v1 code at its defaults against v0): 1e-12 relative or tighter, written where each comparison is made.
  The same machine code on the same inputs; anything beyond round-off ordering is a bug.
* **Against a figure recorded on another run**, possibly on another CPU (the benchmark figures written into a
  shipped policy's ``train.json``, the agents' rows of the committed ``docs/results/``): :data:`RECORDED_RTOL`,
  per environment.  On one CPU the physics kernels give the same bits on every x86-64 target numba compiles for
  (``NUMBA_CPU_NAME=generic`` against the host: identical; between CPUs, see :data:`REFERENCE_CPU`), but a
  policy's matrix arithmetic goes through MKL, which picks its kernels by CPU; float32 actions then differ in the
  last bits and the difference grows along a closed-loop trajectory.

Measured on the shipped policies (``agents/policies/``) against the figures recorded when they were shipped,
on a CPU other than the one that recorded them, under every kernel path that can be forced (default,
``MKL_CBWR=COMPATIBLE``, ``MKL_CBWR=AVX2``, ``ATEN_CPU_CAPABILITY=default``/``avx2``,
``NUMBA_CPU_NAME=generic``, and ``MKL_CBWR=COMPATIBLE`` with ``NUMBA_CPU_NAME=generic``), largest relative
difference over every recorded figure of every full-size suite:

* DropTest (``agent:sac``, 1.5 s drops): 1.75e-6 (``far25_limit`` efficiency, ``MKL_CBWR=COMPATIBLE``);
* Retraction (``agent:td3``, 12 s closed loop): 9.4e-5 there (``nose_high`` force RMS error,
  ``MKL_CBWR=COMPATIBLE``), but 5.4e-4 with MKL's default kernels on the CPU of the committed leaderboard (the
  ``monte_carlo`` mean peak actuator force, 9,631.68 N against the recorded 9,636.90 N).

The tolerances keep a margin of about 6 and 4 over those.

On an AMD EPYC (2026-12-21), ``python -m agents.drift`` (which measures this on any machine,
``docs/reproducibility.md``) found the recorded figures bit for bit with MKL's default kernels. Under
``MKL_CBWR=COMPATIBLE`` it found 1.75e-6 (DropTest, ``far25_limit`` efficiency) and 9.4e-5 (Retraction, the
``monte_carlo`` mean peak actuator force). Under ``MKL_CBWR=AVX2`` it found 1.75e-6 and 2.2e-4. All of these are
inside the tolerances.
"""

#: Comparisons with a figure recorded on another run (possibly another CPU), per environment name.
RECORDED_RTOL = {"DropTest": 1e-5, "Retraction": 2e-3}

#: A normalized score's tolerance in points (0 the best fixed orifice, 100 the per-drop optimum), beside the
#: relative one: a score near 0 moves by little in points and by much relative to itself. Measured: ``agent:sac``'s
#: ``far25_limit`` score, -9.38772 recorded on the Intel Xeon and -9.38712 on an AMD EPYC (6.0e-4 points, 6.4e-5
#: relative), from peaks 2e-7 apart.
SCORE_ATOL = 0.01

#: Suites whose agent rows come back only on the CPU that wrote the committed leaderboard, per environment. On an
#: AMD EPYC (2026-12-21) ``agent:td3``'s in-service rows moved by up to 8.2 % from the Xeon's (``in_service_nose_high``
#: peak actuator force 9,986.5 N against 10,883.1 N; ``in_service_high_airspeed`` peak lock torque 3.8 %), while
#: its other rows, ``in_service_nominal`` included, moved by at most 2.1e-5. One retraction each, against the
#: latching up-lock, whose latch and peak-hold are thresholds: a last-bit difference in an action can move such an
#: event by a step, and a peak with it (not traced further).
CPU_DEPENDENT_SUITES = {"Retraction": ("in_service_nose_high", "in_service_high_airspeed")}

#: The CPU (:func:`gear_env.speed.cpu_model`) on which the physics references of ``tests/data/`` reproduce bit for
#: bit: every test run there, CI's included, has matched their digests. On an AMD EPYC (2026-12-21) the digests of
#: 7 of the 12 v0 drop cases differ, while every sampled figure and metric of the drops, retractions and open-loop
#: actuator runs is within 1e-12. One closed loop is not: Actuator-v0's PID episode, whose sampled rewards (small
#: squared tracking errors) are 1.9e-9 from the recorded ones, its velocities 1.1e-9 and its return 2.1e-11.
#: Round-off moves with the CPU, so the references' digests hold on the reference CPU only; another CPU gets its own,
#: recorded from the code whose figures match the references within the cross-CPU spread
#: (``tests/data/record_cpu_digests.py``, :func:`v0_digests`), so that v0 is pinned bit for bit there too.
#: Named by its model name alone: its family and model numbers were not recorded with the references, so another
#: Xeon generation of the same generic name would be taken for it (and fail the digests it does not give).
REFERENCE_CPU = "Intel(R) Xeon(R) Processor"
#: Physics figures within one CPU kind: round-off of the comparison itself.
PHYSICS_RTOL = 1e-12
#: Physics figures recorded on another CPU kind: the largest measured difference (1.9e-9, above), times about 50.
PHYSICS_CROSS_CPU_RTOL = 1e-7


def cpu_kind() -> str:
    """The model name with its family and model numbers (``/proc/cpuinfo``): a VM may show a generic model name
    ("AMD EPYC") for CPUs of several generations, whose round-off (their libm paths) need not agree."""
    from gear_env.speed import cpu_model

    numbers = {}
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                key, _, value = line.partition(":")
                if key.strip() in ("cpu family", "model") and key.strip() not in numbers:
                    numbers[key.strip()] = value.strip()
    except OSError:
        pass
    detail = ", ".join(f"{key} {value}" for key, value in numbers.items())
    return f"{cpu_model()} ({detail})" if detail else cpu_model()


def v0_digests(section: str, recorded: dict) -> dict | None:
    """``case -> digest`` of the v0 references' ``section`` (``"drop"``, ``"retraction"``, ``"episodes"``) for this
    CPU: on :data:`REFERENCE_CPU` the references' own (``recorded``, their cases), elsewhere those that
    ``tests/data/record_cpu_digests.py`` recorded for this :func:`cpu_kind`, or ``None`` where it recorded none."""
    import json
    from pathlib import Path

    if on_reference_cpu():
        return {case: record["digest"] for case, record in recorded.items()}
    path = Path(__file__).with_name("data") / "v0_cpu_digests.json"
    mine = json.loads(path.read_text())["cpus"].get(cpu_kind()) if path.exists() else None
    return None if mine is None else mine[section]


def on_reference_cpu() -> bool:
    """Whether this machine's CPU is :data:`REFERENCE_CPU`, where the physics references reproduce bit for bit."""
    from gear_env.speed import cpu_model

    return cpu_model() == REFERENCE_CPU


def recorded_physics_rtol() -> float:
    """The tolerance for a physics figure of ``tests/data/``: :data:`PHYSICS_RTOL` on the reference CPU,
    :data:`PHYSICS_CROSS_CPU_RTOL` on another."""
    return PHYSICS_RTOL if on_reference_cpu() else PHYSICS_CROSS_CPU_RTOL
