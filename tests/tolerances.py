"""How closely a figure must reproduce, by where the reference was computed.

Two kinds of comparison, never mixed (``docs/reproducibility.md``):

* **Within one run** (vector against singles, batch against rows, a zero residual against its base, the
  v1 code at its defaults against v0): 1e-12 relative or tighter, written where each comparison is made.
  The same machine code on the same inputs; anything beyond round-off ordering is a bug.
* **Against a figure recorded on another run**, possibly on another CPU (the benchmark figures written into a
  shipped policy's ``train.json``, the agents' rows of the committed ``docs/results/``): :data:`RECORDED_RTOL`,
  per environment.  The physics kernels give the same bits on every x86-64 target numba compiles for
  (``NUMBA_CPU_NAME=generic`` against the host: identical), but a policy's matrix arithmetic goes through MKL,
  which picks its kernels by CPU; float32 actions then differ in the last bits and the difference grows along a
  closed-loop trajectory.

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
