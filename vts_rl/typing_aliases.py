"""Type names of the public API's annotations (documentation and mypy; numba ignores them)."""

from __future__ import annotations

import os
from typing import Any, Union

from numpy.typing import ArrayLike

# a file or folder path as the public functions take it
PathLike = Union[str, "os.PathLike[str]"]

# one row of a report: an episode's method, scenario, reference, seed and metrics (JSON-ready values)
Row = dict[str, Any]

# A float or a numpy array: the argument and result of a compiled function that numpy callers also pass
# arrays to. Any to mypy: numba's dispatcher does not carry a type variable from argument to result.
FloatOrArray = Any

__all__ = ["ArrayLike", "FloatOrArray", "PathLike", "Row"]
