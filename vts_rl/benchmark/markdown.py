"""Markdown pieces shared by the report's sections: number formatting and tables."""

from __future__ import annotations

from typing import Any, Sequence


def fmt(x: float | None, digits: int = 3) -> str:
    """A number with 3 significant-ish digits (0 decimals from 100, 1 from 10); "-" for None."""
    if x is None:
        return "-"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.{digits}f}"


def table(header: Sequence[str], body: Sequence[Sequence[Any]]) -> str:
    """A markdown table from a header and rows of cells."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in body]
    return "\n".join(out)
