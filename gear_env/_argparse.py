"""``argparse`` types of the package's commands: a bad count is a usage error (exit 2), not a traceback."""

import argparse


def positive_int(text: str) -> int:
    """An integer of at least 1."""
    return _int_at_least(text, 1)


def non_negative_int(text: str) -> int:
    """An integer of at least 0."""
    return _int_at_least(text, 0)


def positive_ints(text: str) -> tuple:
    """A comma-separated list of integers of at least 1."""
    return tuple(positive_int(part) for part in text.split(","))


def _int_at_least(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}, got {value}")
    return value
