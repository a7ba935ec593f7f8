"""Markdown tables for the records in docs/: the cells already formatted,
so a record shows each figure at the precision its uncertainty supports
(pandas' to_markdown would add the tabulate dependency and format alike
for a whole column)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """The table's lines: a header, its rule and one line a row."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows]
    return lines
