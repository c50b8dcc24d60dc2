"""The one place that says how the physics is compiled.

Every equation in :mod:`gear_env.physics` is written once, with element-wise
NumPy operations only, and decorated with :func:`kernel`.  The same function
then runs on scalars inside the compiled integrator and on whole arrays when
called from Python (numba compiles one specialization per argument type), so
the single environment, the vector environment and the tests share one copy
of each equation (:data:`inline_kernel` for the small composites of the
integrator's innermost loop).  ``cache=True`` keeps the machine code in ``__pycache__`` so
that only the first run on a machine pays for compilation.
"""

import hashlib
import os
import types
from pathlib import Path

import numba

#: The packages whose modules define kernels, and where they are.
KERNEL_PACKAGES = ("physics", "envs")
#: The file that sets how they are compiled (this one), relative to the package root.
COMPILE_OPTIONS_FILE = "_jit.py"
PACKAGE_ROOT = Path(__file__).resolve().parent


def invalidate_stale_cache(root: Path = PACKAGE_ROOT) -> bool:
    """Delete the cached machine code of every kernel when any kernel source changed; ``True`` if it did.

    numba checks a cached function against its own file only: a kernel that
    calls another one compiled into it keeps the old callee after the callee's
    file changes (a widened state, a new parameter layout), and runs wrong
    code.  So the cache lives as long as all the kernel sources are what they
    were: their digest is kept beside it, and when it differs every
    ``*.nbi``/``*.nbc`` of those packages goes.  A read-only install leaves
    the cache (and the stamp) to numba's own fallback directory.
    """
    sources = sorted(path for package in KERNEL_PACKAGES for path in (root / package).glob("*.py"))
    # This file too: numba's cache key holds the bytecode and the signature, not the compile options below.
    options = root / COMPILE_OPTIONS_FILE
    if options.exists():
        sources.append(options)
    digest = hashlib.sha256(b"".join(path.name.encode() + path.read_bytes() for path in sources)).hexdigest()
    stamp = root / "__pycache__" / "kernel-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    try:
        for package in KERNEL_PACKAGES:
            for cached in (root / package / "__pycache__").glob("*.nb[ic]"):
                cached.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        return False
    return True


invalidate_stale_cache()

#: How a division by zero behaves in a kernel: IEEE 754 (``±inf`` or NaN, as NumPy's arrays do), not Python's
#: ``ZeroDivisionError``.  Python's model tests every divisor and keeps an exception exit at each division: in a
#: compiled loop over 4,096 members the DropTest-v0 derivative took 69 ns a call, 31 ns with this model, and its
#: stiffness bound 57 against 12; the integrator's serial step, whose RK4 stages wait on one another, 15-30 %
#: less.  The same bits: a non-zero divisor divides exactly as before.  The parameters are validated where they
#: are made, so no valid plant divides by zero; a non-finite state is what every caller already checks and
#: reports.  A kernel called on scalars now divides as it does on arrays.
ERROR_MODEL = "numpy"

kernel = numba.njit(cache=True, nogil=True, error_model=ERROR_MODEL)

#: A :data:`kernel` that numba inlines into every compiled caller (its own IR, before LLVM): the small
#: composites of the integrator's innermost loop (forces, derivatives, stiffness bounds).  Called
#: through a function boundary they cost an atomic reference-count update per array argument (a packed
#: parameter row) and block LLVM's optimization across them: the drop derivative took 160 ns a call
#: so, 121 ns inlined (87 ns with the ``lazy_select`` branches inlined too, their dispatch of fixed arity).
#: The environments' per-member update (``_update_one``, ``write_observation``, ``read_sensors``) is one
#: too: called once per member with a dozen of the batch's arrays, its reference counts are the same
#: counters on every thread, and on two cores that contention cost DropTest-v0's threaded update at
#: N = 4,096 about 120 ns a member, 45 ns inlined.
inline_kernel = numba.njit(cache=True, nogil=True, inline="always", error_model=ERROR_MODEL)

# OpenMP threads spin-wait by default: with another busy process on this 2-core machine
# (an RL learner beside its environments, say) the threaded DropTest step fell from 1.4M to
# 127k env-steps/s at N = 4096. Passive waiting keeps 850k there and 1.2M on an idle
# machine (numba's own work queue: 830k and 1.0M). Read when numba first loads its OpenMP
# layer; OMP_WAIT_POLICY or NUMBA_THREADING_LAYER set by the user still win.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def threaded_kernel(function):
    """Compile ``function`` a second time with its ``numba.prange`` loops run on all cores.

    numba names a cache entry after the function's qualified name, so the
    threaded compilation gets a renamed copy of the same code object;
    otherwise it would load the serial compilation from the cache.
    """
    twin = types.FunctionType(
        function.__code__, function.__globals__, function.__name__ + "_threaded", function.__defaults__
    )
    twin.__qualname__ = function.__qualname__ + "_threaded"
    twin.__doc__ = function.__doc__
    return numba.njit(cache=True, nogil=True, parallel=True, error_model=ERROR_MODEL)(twin)


def compiled_entry(dispatcher, arguments: tuple):
    """The machine code of ``dispatcher`` for exactly the numba types of ``arguments``, called as
    ``entry(*arguments)`` (compiled, or loaded from the cache, if it is not yet).

    At every call a dispatcher works out each argument's numba type to choose its compilation: for the
    DropTest step kernel's 20 arguments 0.68 of its 1.38 us of call overhead on the AMD EPYC (a no-op
    kernel of those arguments, ``timeit``). The entry skips that choice, so the caller must pass arguments
    of these same types at every call (arrays of the same dtype, dimensions, layout and writability): it
    reads other types as the wrong memory rather than refusing them. A simulator's step over all its
    members passes only the arrays it owns, which keep their types for its life.
    """
    return dispatcher.compile(tuple(dispatcher.typeof_pyval(argument) for argument in arguments))
