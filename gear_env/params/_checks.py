"""Field checks shared by the parameter dataclasses.

Each raises ``ValueError`` naming the field and the offending value, so a bad
configuration fails where it is made, not deep inside an integration.
"""

import math
import numbers

import numpy as np


def is_finite_number(value) -> bool:
    """Whether ``value`` is a real number (not a bool) that a float holds finitely."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond a float's range
        return False


def finite(name, value):
    if not is_finite_number(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")


def flag(name, value) -> bool:
    """``True`` or ``False`` (a NumPy bool too, as the environments' flags), as a Python bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def positive(name, value):
    finite(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")


def non_negative(name, value):
    finite(name, value)
    if value < 0.0:
        raise ValueError(f"{name} must be non-negative, got {value!r}")


def count(name, value, least=1):
    """An integer (not a bool) of at least ``least``, as an int."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        kind = "a positive integer" if least == 1 else f"an integer of at least {least}"
        raise ValueError(f"{name} must be {kind}, got {value!r}")
    return int(value)


def within(name, value, low, high):
    finite(name, value)
    if not low <= value <= high:
        raise ValueError(f"{name} must lie in [{low}, {high}], got {value!r}")


def one_of(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}, got {value!r}")
