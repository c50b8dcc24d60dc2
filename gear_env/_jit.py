"""The one place that says how the physics is compiled.

Every equation in :mod:`gear_env.physics` is written once, with element-wise
NumPy operations only, and decorated with :func:`kernel`.  The same function
then runs on scalars inside the compiled integrator and on whole arrays when
called from Python (numba compiles one specialization per argument type), so
the single environment, the vector environment and the tests share one copy
of each equation.  ``cache=True`` keeps the machine code in ``__pycache__`` so
that only the first run on a machine pays for compilation.
"""

import numba

kernel = numba.njit(cache=True, nogil=True)
