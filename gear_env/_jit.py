"""The one place that says how the physics is compiled.

Every equation in :mod:`gear_env.physics` is written once, with element-wise
NumPy operations only, and decorated with :func:`kernel`.  The same function
then runs on scalars inside the compiled integrator and on whole arrays when
called from Python (numba compiles one specialization per argument type), so
the single environment, the vector environment and the tests share one copy
of each equation.  ``cache=True`` keeps the machine code in ``__pycache__`` so
that only the first run on a machine pays for compilation.
"""

import os
import types

import numba

kernel = numba.njit(cache=True, nogil=True)

if "NUMBA_THREADING_LAYER" not in os.environ:
    # numba's own work queue rather than OpenMP, whose threads spin-wait: with another
    # busy process on this 2-core machine the threaded DropTest step ran at 127k
    # env-steps/s under OpenMP against 830k with the work queue (N = 4096).
    numba.config.THREADING_LAYER = "workqueue"


def threaded_kernel(function):
    """Compile ``function`` a second time with its ``numba.prange`` loops run on all cores.

    numba names a cache entry after the function's qualified name, so the
    threaded compilation gets a renamed copy of the same code object;
    otherwise it would load the serial compilation from the cache.
    """
    twin = types.FunctionType(function.__code__, function.__globals__, function.__name__ + "_threaded")
    twin.__qualname__ = function.__qualname__ + "_threaded"
    twin.__doc__ = function.__doc__
    return numba.njit(cache=True, nogil=True, parallel=True)(twin)
