"""What every format reader returns and how it refuses (``docs/external/formats.md``): a :class:`Table` of float64
columns of one length, or a :class:`FormatError` naming the file, the column or variable and the row or line."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.core.errors import InputError
from comparisons.core.inputs import duplicates, quote

#: the install hint of the optional readers (h5py for MATLAB v7.3, ccsds-ndm for AEM XML)
FORMATS_EXTRA = "pip install 'deploying-boom-xval[formats]'"
#: how many of a file's column names an error message lists
SHOWN_NAMES = 20


class FormatError(InputError):
    """A file that cannot be read as the table it claims to be; the message names the file and the column,
    variable, row or line."""


@dataclass(frozen=True)
class Table:
    """A file's columns as float64 arrays of one length (the wanted ones, or all), every name the file offers (for
    messages), the format read and what the file says about its columns (``docs/external/formats.md``)."""

    columns: dict[str, np.ndarray]
    names: tuple[str, ...]
    format: str
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def n_rows(self) -> int:
        """The common length of the columns (0 without columns)."""
        return next((len(v) for v in self.columns.values()), 0)


def shown(names: Sequence[str]) -> str:
    """The first names of a file, quoted, for a message (``'a', 'b', ...``)."""
    return ", ".join(quote(n) for n in names[:SHOWN_NAMES]) + (", ..." if len(names) > SHOWN_NAMES else "")


def refuse_duplicates(path: Path, names: Sequence[str], what: str = "column") -> None:
    """A name that appears twice is refused (which one is meant is not clear)."""
    twice = duplicates(list(names))
    if twice:
        raise FormatError(f"{path}: the {what} {quote(twice[0])} appears twice: which one is meant is not clear")


def refuse_absent(path: Path, wanted: Sequence[str], names: Sequence[str], roles: Mapping[str, str] | None) -> None:
    """The first wanted column the file does not have, named with what it is mapped to (``roles``) and the names
    the file has."""
    have = set(names)
    absent = [c for c in wanted if c not in have]
    if absent:
        role = roles.get(absent[0]) if roles else None
        mapped = f" (mapped to {role})" if role else ""
        raise FormatError(f"{path}: no column {quote(absent[0])}{mapped}; it has {shown(names)}")


def wanted_list(wanted: Sequence[str] | None) -> list[str] | None:
    """The wanted column names once each, in order (None: all)."""
    if wanted is None:
        return None
    if isinstance(wanted, str):
        raise TypeError("wanted: a sequence of column names, not one string")
    return list(dict.fromkeys(wanted))


def one_length(path: Path, columns: Mapping[str, np.ndarray]) -> None:
    """The columns share one length, or FormatError naming two that differ."""
    items = [(k, len(v)) for k, v in columns.items()]
    for b, nb in items[1:]:
        if nb != items[0][1]:
            a, na = items[0]
            raise FormatError(
                f"{path}: column {quote(a)} has {na} rows, column {quote(b)} {nb}: a table's columns share its rows"
            )


def longest(columns: Mapping[str, int]) -> list[str]:
    """The names of the columns of the greatest length (what ``wanted=None`` returns of a file whose arrays differ
    in length: the samples, not the scalars and settings beside them)."""
    if not columns:
        return []
    n = max(columns.values())
    return [k for k, v in columns.items() if v == n]


def grid_phrase(n_grid: int | None) -> str:
    """``, more than a trajectory of the scenario's N-time grid may have`` (nothing without a grid)."""
    return f", more than a trajectory of the scenario's {n_grid}-time grid may have" if n_grid else ""


def too_many_rows(path: Path, what: str, n: int, max_rows: int, n_grid: int | None) -> FormatError:
    """The refusal of a column or array of more rows than a read may take."""
    return FormatError(f"{path}: {what} has {n} rows{grid_phrase(n_grid)} (at most {max_rows} rows)")
