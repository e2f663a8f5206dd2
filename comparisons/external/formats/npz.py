"""A NumPy ``.npz`` archive (``numpy.savez``/``savez_compressed``): each array a member ``NAME.npy`` of a zip file.

Column names: a 1-D array is the column ``NAME``; a 2-D array of shape (n, m) gives the columns ``NAME[:,0]`` ..
``NAME[:,m-1]`` (0-based, NumPy's indexing), each of n rows. A 0-D array, an array of three or more dimensions, and
an array of text, dates, complex numbers, records or objects are no columns (named when wanted). Before anything is
loaded: the zip directory's uncompressed sizes bound the archive (a zip bomb is refused unread), each member's
``.npy`` header (``numpy.lib.format``) gives its shape and dtype, checked against the directory's size and the row
and column caps; then only the wanted arrays are read, never with pickle (an object array is refused by name).
"""

from __future__ import annotations

import math
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from comparisons.core.inputs import MAX_COLUMNS, MAX_TRAJECTORY_BYTES, quote, regular_file
from comparisons.external.formats.base import (
    FormatError,
    Table,
    longest,
    one_length,
    refuse_absent,
    refuse_duplicates,
    too_many_rows,
)

#: the most members an archive may have, and the largest .npy header read (numpy's own default)
MAX_MEMBERS = MAX_COLUMNS
MAX_HEADER_BYTES = 10_000


@dataclass(frozen=True)
class Member:
    """One ``.npy`` member as its header declares it."""

    name: str
    info: zipfile.ZipInfo
    shape: tuple[int, ...]
    dtype: np.dtype
    fortran: bool
    reason: str | None  # why it gives no columns (None: it does)

    def columns(self) -> list[str]:
        if self.reason is not None:
            return []
        if len(self.shape) == 1:
            return [self.name]
        return [f"{self.name}[:,{k}]" for k in range(self.shape[1])]


def _kind_reason(dtype: np.dtype, shape: tuple[int, ...]) -> str | None:
    """Why an array of this dtype and shape gives no columns (None: it gives columns)."""
    if dtype.hasobject:
        return "an object array (reading it needs pickle, which is never used on a user's file)"
    if dtype.kind in "US":
        return f"an array of text ({dtype.str}), not numbers"
    if dtype.kind == "c":
        return f"an array of complex numbers ({dtype.str})"
    if dtype.kind in "mM":
        return f"an array of dates or durations ({dtype.str}): write them as seconds"
    if dtype.kind == "V" or dtype.names:
        return "a structured (record) array: save each field as an array of its own"
    if dtype.kind not in "biuf":
        return f"an array of {dtype.str}, not numbers"
    if len(shape) == 0:
        return "a 0-D array (a single value)"
    if len(shape) > 2:
        return f"a {len(shape)}-D array {shape}: a table's columns are 1-D, or the columns of a 2-D array"
    if len(shape) == 2 and shape[1] > MAX_COLUMNS:
        return f"a 2-D array of {shape[1]} columns, more than {MAX_COLUMNS}"
    return None


def _header(path: Path, zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> Member:
    """A member's ``.npy`` header, read alone (the data stays compressed), checked against the zip directory."""
    from numpy.lib import format as npy

    name = info.filename[: -len(".npy")]
    try:
        with zf.open(info) as fh:
            version = npy.read_magic(fh)
            if version == (1, 0):
                shape, fortran, dtype = npy.read_array_header_1_0(fh, max_header_size=MAX_HEADER_BYTES)
            elif version == (2, 0):
                shape, fortran, dtype = npy.read_array_header_2_0(fh, max_header_size=MAX_HEADER_BYTES)
            else:
                raise FormatError(f"{path}: array {quote(name)}: .npy format version {version}, not read "
                                  "(1.0 and 2.0 are)")  # fmt: skip
            offset = fh.tell()
    except FormatError:
        raise
    except (ValueError, OSError, EOFError, zipfile.BadZipFile, RuntimeError) as exc:
        what = f"{type(exc).__name__}: {quote(str(exc))}"
        raise FormatError(f"{path}: array {quote(name)}: not a readable .npy header ({what})") from None
    shape = tuple(int(n) for n in shape)
    reason = _kind_reason(dtype, shape)
    if not dtype.hasobject:
        declared = math.prod(shape) * dtype.itemsize
        if info.file_size != offset + declared:
            raise FormatError(
                f"{path}: array {quote(name)}: its header says {shape} of {dtype.str} ({declared} bytes), the archive "
                f"holds {info.file_size - offset} bytes of data: a damaged or forged member"
            )
    return Member(name, info, shape, dtype, fortran, reason)


def read(
    path: Path,
    *,
    wanted: Sequence[str] | None,
    max_rows: int,
    n_grid: int | None = None,
    roles: Mapping[str, str] | None = None,
) -> Table:
    """The wanted columns (all: None, those of the longest arrays) of an ``.npz`` archive as floats, every array's
    shape and the archive's uncompressed size checked before anything is loaded."""
    from numpy.lib import format as npy

    regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise FormatError(f"{path}: not a .npz archive (a zip file of .npy arrays): {quote(str(exc))}") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > MAX_MEMBERS:
            raise FormatError(f"{path}: {len(infos)} members, more than the {MAX_MEMBERS} a .npz file may have")
        arrays = [i for i in infos if i.filename.endswith(".npy")]
        refuse_duplicates(path, [i.filename[:-4] for i in arrays], "array")
        unpacked = sum(i.file_size for i in infos)  # the zip directory's word, checked again per member below
        if unpacked > MAX_TRAJECTORY_BYTES:
            raise FormatError(
                f"{path}: {unpacked} bytes uncompressed (the zip directory), more than the {MAX_TRAJECTORY_BYTES} "
                "a trajectory file may have: not unpacked"
            )
        members = [_header(path, zf, i) for i in arrays]
        names = [c for m in members for c in m.columns()]
        if len(names) > MAX_COLUMNS:
            raise FormatError(f"{path}: {len(names)} columns, more than {MAX_COLUMNS}")
        refuse_duplicates(path, names)
        of_column = {c: m for m in members for c in m.columns()}
        if wanted is None:
            columns = longest({c: m.shape[0] for c, m in of_column.items()})
        else:
            columns = list(wanted)
            by_name = {m.name: m for m in members}
            for c in columns:
                if c not in of_column and c in by_name:
                    m = by_name[c]
                    hint = m.reason or f"a 2-D array {m.shape}: its columns are {quote(f'{c}[:,0]')} .."
                    raise FormatError(f"{path}: no column {quote(c)}: the array {quote(c)} is {hint}")
            refuse_absent(path, columns, names, roles)
        needed = list(dict.fromkeys(of_column[c] for c in columns))
        for m in needed:  # before any is loaded
            if m.shape[0] > max_rows:
                raise too_many_rows(path, f"the array {quote(m.name)} {m.shape}", m.shape[0], max_rows, n_grid)
        loaded: dict[str, np.ndarray] = {}
        for m in needed:
            try:
                with zf.open(m.info) as fh:
                    loaded[m.name] = npy.read_array(fh, allow_pickle=False, max_header_size=MAX_HEADER_BYTES)
            except (ValueError, OSError, EOFError, zipfile.BadZipFile, RuntimeError) as exc:
                what = f"{type(exc).__name__}: {quote(str(exc))}"
                raise FormatError(f"{path}: array {quote(m.name)}: not readable ({what})") from None
    out: dict[str, np.ndarray] = {}
    for c in columns:
        m = of_column[c]
        arr = loaded[m.name]
        col = arr if arr.ndim == 1 else arr[:, int(c[len(m.name) + 3 : -1])]
        out[c] = np.ascontiguousarray(col, dtype=np.float64)
    one_length(path, out)
    skipped = {m.name: m.reason for m in members if m.reason}
    return Table(out, tuple(names), "npz", {"not_columns": skipped} if skipped else {})
