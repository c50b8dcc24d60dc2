"""Validation of the environments' arguments (``ValueError`` naming the argument) and autoreset modes."""

import math
import numbers
from collections.abc import Mapping

from gymnasium.vector import AutoresetMode

from gear_env.params._checks import count, finite, flag, is_finite_number


def check_range(name, value):
    """``None`` or a finite ``(low, high)`` pair of floats with ``low <= high``; ``ValueError`` naming ``name``."""
    if value is None:
        return None
    try:
        pair = list(value)
        if any(isinstance(v, bool) or not isinstance(v, numbers.Real) for v in pair):
            raise TypeError("not numbers")  # a string of digits or a bool is not a bound
        low, high = (float(v) for v in pair)
    except (TypeError, ValueError, OverflowError) as error:
        raise ValueError(f"{name} must be None or a (low, high) pair of numbers, got {value!r}") from error
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise ValueError(f"{name} must be a finite (low, high) pair with low <= high, got {value!r}")
    return low, high


def check_weight(name, value):
    """A finite non-negative reward weight, as a float; ``ValueError`` naming ``name``."""
    if not is_finite_number(value) or value < 0:
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")
    return float(value)


def check_number(name, value):
    """A finite real number (not a bool), as a float; ``ValueError`` naming ``name``."""
    finite(name, value)
    return float(value)


def check_options(options) -> dict:
    """``reset``'s ``options``: ``None`` or a mapping, as a new dict; ``ValueError`` otherwise."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be None or a dict of scenario knobs, got {options!r}")
    return dict(options)


def check_flag(name, value) -> bool:
    """``True`` or ``False`` (a NumPy bool too), as a bool; ``ValueError`` naming ``name`` for anything else (a
    string such as ``"no"`` is truthy, and would have switched the option on)."""
    return flag(name, value)


def check_count(name, value, least=1):
    """An integer (not a bool) of at least ``least``, as an int; ``ValueError`` naming ``name``."""
    return count(name, value, least)


def check_seed(name, seed) -> int | None:
    """``None`` or a non-negative integer (a NumPy integer too, not a bool), as an int; ``ValueError`` naming
    ``name`` otherwise, where Gymnasium's seeding raises its own ``Error``: the single and the vector
    environments take the same seeds."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"{name} must be None or a non-negative int, got {seed!r}")
    return int(seed)


def as_mode(mode) -> AutoresetMode:
    """An :class:`AutoresetMode` from itself or its value."""
    try:
        return mode if isinstance(mode, AutoresetMode) else AutoresetMode(mode)
    except ValueError as error:
        raise ValueError(f"autoreset_mode must be an AutoresetMode or its value, got {mode!r}") from error
