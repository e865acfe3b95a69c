"""One way to check a scenario field and to say what is wrong with it.

Every refusal is a `FieldError` whose message has one form: the field's YAML path,
what is allowed, and the value given, e.g.

    controller.gains.K_p must be 1 or 3 finite numbers > 0, got [-1.0]
    plant.time_step_s must be a number > 0 [s], got -0.001

The command line prefixes where the value was written (`located`): the file, line and
column, or `--set`. Paths are built with `field_path` so that a nested config reports
where it sits in the scenario (`disturbances[0].force_W`). Names that become folder
names are checked by `check_name`.
This module is the bottom layer: it imports nothing from the package.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np

__all__ = [
    "NAME_PATTERN",
    "FieldError",
    "InputError",
    "Verbatim",
    "check_choice",
    "check_flag",
    "check_integer",
    "check_name",
    "check_number",
    "check_vector",
    "describe_range",
    "field_path",
]


class Verbatim(str):
    """A value shown in a refusal as it is, unquoted (text as the user wrote it)."""

    def __repr__(self) -> str:
        return str(self)


def _show(value) -> str:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, str):
        return repr(value)
    return str(value)


class InputError(ValueError):
    """A refused user input, in one line, with where it was written (`location`), if known.

    The command line prints it and exits 2. `location` is a file, `file:line:column`, or
    the option that gave the value, e.g. `--set:1:14`.
    """

    def __init__(self, message: str, location: str | None = None):
        self.message = message
        self.location = location
        super().__init__(f"{location}: {message}" if location else message)

    def located(self, location: str | None) -> InputError:
        """The same refusal, said as written at `location`, unless it already has a location."""
        if location is None or self.location is not None:
            return self
        return self._at(location)

    def _at(self, location: str) -> InputError:
        return InputError(self.message, location)


class FieldError(InputError):
    """A field holds a value outside what it allows: names the path, the range and the value.

    `note` (optional) follows the value, e.g. a measured quantity or a hint.
    """

    def __init__(self, path: str, allowed: str, value, note: str = "",
                 location: str | None = None):
        self.path = path
        self.allowed = allowed
        self.value = value
        self.note = note
        super().__init__(f"{path} must be {allowed}, got {_show(value)}"
                         + (f" ({note})" if note else ""), location)

    def _at(self, location: str) -> FieldError:
        return FieldError(self.path, self.allowed, self.value, self.note, location)


def field_path(parent: str, child: str | int) -> str:
    """The YAML path of `child` inside `parent`: `a.b`, or `a[3]` for a list index."""
    if isinstance(child, int):
        return f"{parent}[{child}]"
    return f"{parent}.{child}" if parent else child


def describe_range(low: float | None = None, high: float | None = None, *,
                   low_open: bool = False, high_open: bool = False, unit: str = "") -> str:
    """Interval text such as `in (0, 0.1] [s]`, `> 0`, `>= 0 [N m]`, or `finite`."""
    def number(x: float) -> str:
        return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else f"{x:.6g}"

    if low is not None and high is not None:
        text = f"in {'(' if low_open else '['}{number(low)}, {number(high)}{')' if high_open else ']'}"
    elif low is not None:
        text = f"{'>' if low_open else '>='} {number(low)}"
    elif high is not None:
        text = f"{'<' if high_open else '<='} {number(high)}"
    else:
        text = "finite"
    return f"{text} [{unit}]" if unit else text


def _is_real(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _inside(x: float, low, high, low_open: bool, high_open: bool) -> bool:
    if not math.isfinite(x):
        return False
    if low is not None and (x <= low if low_open else x < low):
        return False
    return not (high is not None and (x >= high if high_open else x > high))


def check_number(path: str, value, low: float | None = None, high: float | None = None, *,
                 low_open: bool = False, high_open: bool = False, unit: str = "") -> float:
    """`value` as a float if it is a finite real number in the range; else FieldError."""
    allowed = "a number " + describe_range(low, high, low_open=low_open, high_open=high_open,
                                           unit=unit)
    if not _is_real(value) or not _inside(float(value), low, high, low_open, high_open):
        raise FieldError(path, allowed.replace("a number finite", "a finite number"), value)
    return float(value)


def check_integer(path: str, value, low: int | None = None, high: int | None = None, *,
                  high_open: bool = False, unit: str = "") -> int:
    """`value` as an int if it is an integer (not a bool) in [low, high]; else FieldError."""
    allowed = "an integer " + describe_range(low, high, high_open=high_open, unit=unit)
    if (isinstance(value, bool) or not isinstance(value, (int, np.integer))
            or not _inside(float(value), low, high, False, high_open)):
        raise FieldError(path, allowed.replace("an integer finite", "an integer"), value)
    return int(value)


def check_flag(path: str, value) -> bool:
    """`value` if it is true or false; else FieldError."""
    if not isinstance(value, (bool, np.bool_)):
        raise FieldError(path, "true or false", value)
    return bool(value)


NAME_PATTERN = re.compile(r"[A-Za-z0-9_.-]+")
"""What a name that becomes a folder name may hold (and it must not be `.` or `..`)."""


def check_name(path: str, value) -> str:
    """`value` if it can serve as one folder name (NAME_PATTERN, not `.` or `..`); else FieldError."""
    if (not isinstance(value, str) or not NAME_PATTERN.fullmatch(value)
            or value in (".", "..")):
        raise FieldError(path, "a name of letters, digits, '_', '.' and '-' (not '.' or '..'), "
                         "used as a folder name", value)
    return value


def check_choice(path: str, value, choices: Sequence[str]):
    """`value` if it is one of `choices`; else FieldError listing them."""
    if value not in choices:
        raise FieldError(path, "one of " + ", ".join(repr(c) for c in choices), value)
    return value


def check_vector(path: str, values, size: int | None, low: float | None = None,
                 high: float | None = None, *, low_open: bool = False, high_open: bool = False,
                 unit: str = "", broadcast: bool = False) -> np.ndarray:
    """`values` as a float array of `size` entries, each in the range; else FieldError.

    With `broadcast`, one entry also serves, meaning that value for every one of `size`
    (a gain list `[k]` means k I). `size` None accepts any non-empty length. A list of the
    right length with one bad entry is reported at that entry (`path[i]`).
    """
    if size is None:
        count = "one or more"
    elif broadcast and size != 1:
        count = f"1 or {size}"
    else:
        count = str(size)
    noun = "finite number" if count == "1" else "finite numbers"
    if low is None and high is None:
        bound = f" [{unit}]" if unit else ""
    else:
        bound = " " + describe_range(low, high, low_open=low_open, high_open=high_open, unit=unit)
    allowed = f"a list of {count} {noun}{bound}"
    if not isinstance(values, (list, tuple, np.ndarray)):
        raise FieldError(path, allowed, values)
    items = list(np.asarray(values, dtype=object).reshape(-1))
    length_ok = (len(items) >= 1 if size is None
                 else len(items) == size or (broadcast and len(items) == 1))
    if not length_ok:
        raise FieldError(path, allowed, values)
    for i, x in enumerate(items):
        check_number(field_path(path, i), x, low, high, low_open=low_open, high_open=high_open,
                     unit=unit)
    array = np.asarray(items, dtype=float)
    if broadcast and size is not None and array.size == 1:
        array = np.full(size, array[0])
    return array
