"""Branches in the kernels that stay scalars on scalars and compute only the branch taken.

Inside a compiled kernel ``np.where`` on scalars returns a 0-d array (an allocation per call in the
integrator's inner loop) and evaluates both branches.  :func:`select` compiles to a plain branch on
scalars and to ``np.where`` when any argument is an array; :func:`lazy_select` builds a kernel-callable
``f(flag, *args)`` that on a scalar flag calls only the function of the branch taken, so an in-service term
that is switched off costs (almost) nothing in the integrator.  Otherwise both are ``np.where``.  Either returns
the selected value unchanged: the in-service terms use them to fall back to v0's value bit for bit.
"""

import numpy as np
from numba import types
from numba.extending import overload

from gear_env._jit import kernel


@kernel
def zero(*args):
    """``0.0`` whatever the arguments: the ``off`` branch of a term that vanishes."""
    return 0.0


def _any_array(values) -> bool:
    return any(isinstance(value, types.Array) for value in values)


def select(condition, if_true, if_false):
    """``if_true`` where ``condition``, else ``if_false`` (element-wise, as ``np.where``)."""
    return np.where(condition, if_true, if_false)


@overload(select)
def _select(condition, if_true, if_false):
    if not _any_array((condition, if_true, if_false)):

        def scalar(condition, if_true, if_false):
            return if_true if condition else if_false

        return scalar

    def array(condition, if_true, if_false):
        return np.where(condition, if_true, if_false)

    return array


def lazy_select(on, off, packed_last=True):
    """``f(flag, *args)``: ``on(*args)`` where ``flag > 0``, else ``off(*args)``; ``on``, ``off`` compiled kernels.

    When ``flag`` and every argument are scalars (the integrator's rows), a branch: only the function of
    the branch taken runs, and both must then return a scalar.  With ``packed_last`` the last argument is
    a packed parameter vector, an array whatever the state's shape, and does not count.  Otherwise
    ``np.where`` of both, so ``on`` must not divide a scalar by zero where ``flag`` is not positive.
    ``off`` may be :func:`zero`, written as the constant.  The dispatch has ``on``'s fixed arity (numba
    inlines no ``*args`` function), so that it and inline kernels as ``on`` and ``off`` inline into the caller.
    """
    arguments = ", ".join(f"a{k}" for k in range(on.py_func.__code__.co_argcount))
    call_on = f"on({arguments})"
    call_off = "0.0" if off is zero else f"off({arguments})"
    namespace = {"np": np, "on": on, "off": off}
    exec(  # the three functions of this arity: the Python one, and its two compiled implementations
        f"def switched(flag, {arguments}):\n    return np.where(flag > 0.0, {call_on}, {call_off})\n"
        f"def branch(flag, {arguments}):\n    if flag > 0.0:\n        return {call_on}\n    return {call_off}\n"
        f"def where(flag, {arguments}):\n    return np.where(flag > 0.0, {call_on}, {call_off})\n",
        namespace,
    )
    switched, branch, where = namespace["switched"], namespace["branch"], namespace["where"]

    @overload(switched, inline="always", strict=False)
    def _switched(flag, *args):
        state = args[:-1] if packed_last else args
        return where if _any_array((flag, *state)) else branch

    switched.__name__ = switched.__qualname__ = f"{on.__name__}_or_{off.__name__}"
    switched.__doc__ = f"``{on.__name__}(*args)`` where ``flag > 0``, else ``{off.__name__}(*args)``."
    return switched
