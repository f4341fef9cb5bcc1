"""Bad input, told apart from bugs.

`UserError` is raised for input a user can fix: configs, suites, command-line
arguments, env arguments, model files. Its message is one line naming the file
(or the argument), the key and the bad value. The CLI prints it and exits with
status 2; any other exception is a bug and keeps its traceback. It subclasses
ValueError so that Python callers catching ValueError (as Gymnasium users do
for bad env arguments) keep working.

`check_number` is the one number check the validators share.
"""

from __future__ import annotations

import math
from typing import Any


class UserError(ValueError):
    """Bad input: the message is one line naming the file or argument, the key and the value."""


def is_number(value: object) -> bool:
    """True for int and float (not bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_number(value: Any, where: str, *, integer: bool = False, low: float | None = None,
                 high: float | None = None, low_open: bool = False, high_open: bool = False, finite: bool = True,
                 error: type[Exception] = UserError) -> Any:
    """Return `value` if it is a number (an int with `integer`) within the bounds, else raise `error`.

    :param value: the value read from the input
    :param where: what the message names first, e.g. ``"configs/x.yaml: model_kwargs.gamma"``
    :param integer: require an int (bool is never a number)
    :param low: lower bound (inclusive unless `low_open`)
    :param high: upper bound (inclusive unless `high_open`)
    :param finite: reject NaN and infinities
    :param error: the exception class raised (a UserError subclass)
    """
    kind = "an integer" if integer else "a finite number" if finite else "a number"
    ok = isinstance(value, int) and not isinstance(value, bool) if integer else is_number(value)
    if ok and finite and not math.isfinite(value):
        ok = False
    if ok and low is not None and (value <= low if low_open else value < low):
        ok = False
    if ok and high is not None and (value >= high if high_open else value > high):
        ok = False
    if not ok:
        raise error(f"{where} must be {kind}{_range_text(low, high, low_open, high_open)}, got {value!r}")
    return value


def _range_text(low, high, low_open, high_open) -> str:
    if low is not None and high is not None:
        return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f" {'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f" {'<' if high_open else '<='} {high:g}"
    return ""
