"""Type checks of the public functions' arguments (docs/python.md "Errors"): a value of the wrong type
raises symdock.UsageError naming the function and the argument, as a value out of range does, instead of
pybind11's TypeError or RuntimeError from the conversion."""

import numbers
import os


def _usage(message):
    from . import UsageError  # the hierarchy lives in the package's __init__
    return UsageError(message)


def path(func, name, value, optional=False):
    """A str or os.PathLike as str (None when optional)."""
    if value is None and optional:
        return None
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        if isinstance(text, str):
            return text
    raise _usage(f"{func}: {name} must be a path (str or os.PathLike), got {type(value).__name__}")


def integer(func, name, value, minimum=None, optional=False):
    """An int (not a bool) >= minimum (None when optional)."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise _usage(f"{func}: {name} must be an integer, got {type(value).__name__}")
    if minimum is not None and value < minimum:
        raise _usage(f"{func}: {name} must be >= {minimum}, got {value}")
    return int(value)


def number(func, name, value, optional=False):
    """A real number (not a bool) as float (None when optional)."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _usage(f"{func}: {name} must be a number, got {type(value).__name__}")
    return float(value)


def pair(func, name, value, optional=True):
    """An (X, Y) pair of numbers as a tuple of floats (None when optional)."""
    if value is None and optional:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
        raise _usage(f"{func}: {name} must be an (X, Y) pair of numbers [m], got {value!r}")
    return (number(func, f"{name}[0]", value[0]), number(func, f"{name}[1]", value[1]))


def boolean(func, name, value):
    """A bool."""
    if not isinstance(value, bool):
        raise _usage(f"{func}: {name} must be a bool, got {type(value).__name__}")
    return value


def text(func, name, value, optional=False):
    """A str (None when optional)."""
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise _usage(f"{func}: {name} must be a str, got {type(value).__name__}")
    return value
