"""The kernels' branches (gear_env.physics._select): one branch taken on scalars, both (np.where) on arrays."""

import numpy as np
import pytest

from gear_env._jit import inline_kernel, kernel
from gear_env.physics._select import lazy_select, select, zero


@inline_kernel
def _inverse(x, packed):
    # The kernels divide by zero into inf (gear_env._jit.ERROR_MODEL): an explicit error shows the branch ran.
    if np.any(np.asarray(x) == 0.0):
        raise ZeroDivisionError("the on branch ran")
    return packed[0] / x


@kernel
def _negated(x, packed):
    return -x * packed[0]


_inverse_or_zero = lazy_select(_inverse, zero)
_inverse_or_negated = lazy_select(_inverse, _negated)


@kernel
def _scalar_calls(flag, x, packed):
    return _inverse_or_zero(flag, x, packed), _inverse_or_negated(flag, x, packed), select(flag > 0.0, x, -x)


def test_scalars_run_only_the_branch_taken():
    packed = np.array([2.0])
    # x = 0 raises in ``_inverse``: off, it is never called.
    assert _scalar_calls(0.0, 0.0, packed) == (0.0, -0.0, -0.0)
    assert _scalar_calls(1.0, 4.0, packed) == (0.5, 0.5, 4.0)
    with pytest.raises(ZeroDivisionError):
        _scalar_calls(1.0, 0.0, packed)


def test_arrays_select_element_wise():
    packed = np.array([2.0])
    flag = np.array([1.0, 0.0, 1.0])
    x = np.array([4.0, 3.0, 8.0])
    np.testing.assert_array_equal(_inverse_or_zero(flag, x, packed), [0.5, 0.0, 0.25])
    np.testing.assert_array_equal(_inverse_or_negated(flag, x, packed), [0.5, -6.0, 0.25])
    np.testing.assert_array_equal(select(flag > 0.0, x, -x), [4.0, -3.0, 8.0])
