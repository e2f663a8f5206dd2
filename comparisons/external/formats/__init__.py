"""The file formats other tools' trajectories come in, one reader each, every read bounded before it happens
(``docs/external/formats.md``): CSV (``delimited``), Parquet, MATLAB ``.mat`` (v5/v7 through scipy, v7.3 through
h5py), NumPy ``.npz`` and the CCSDS Attitude Ephemeris Message (KVN and XML).

One entry point, :func:`read_table`: the wanted columns of a file as float64 arrays of one length, the names the file
offers, the format read and what the file says about its columns. Errors are :class:`FormatError`
(an ``InputError``: exit 2), naming the file and the column, variable, row or line.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from comparisons.core.inputs import quote, regular_file
from comparisons.external.formats.base import FORMATS_EXTRA, FormatError, Table

#: a file's suffix -> the format read (``fmt`` overrides it)
SUFFIXES = {".csv": "csv", ".txt": "csv", ".parquet": "parquet", ".mat": "mat", ".npz": "npz", ".aem": "aem",
            ".kvn": "aem-kvn", ".xml": "aem-xml"}  # fmt: skip
FORMATS = ("csv", "parquet", "mat", "npz", "aem", "aem-kvn", "aem-xml")

__all__ = ["FORMATS", "FORMATS_EXTRA", "SUFFIXES", "FormatError", "Table", "format_of", "read_table"]


def format_of(path: Path, fmt: str | None = None) -> str:
    """The format a file is read as: ``fmt`` if given, else its suffix's (FormatError for another)."""
    if fmt is not None:
        if fmt not in FORMATS:
            raise FormatError(f"{path}: format {quote(fmt)}: one of {', '.join(FORMATS)}")
        return fmt
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        regular_file(path, "trajectory file")
        known = ", ".join(SUFFIXES)
        raise FormatError(f"{path}: a trajectory file is one of {known}, got {quote(Path(path).suffix)}")
    return SUFFIXES[suffix]


def read_table(
    path: Path,
    *,
    wanted: Sequence[str] | None,
    max_rows: int,
    delimiter: str = ",",
    fmt: str | None = None,
    n_grid: int | None = None,
    roles: Mapping[str, str] | None = None,
) -> Table:
    """The ``wanted`` columns of ``path`` (None: all; for a file whose arrays differ in length, those of the longest)
    as float64 arrays of one length, at most ``max_rows`` rows, every read bounded before it happens.

    ``fmt`` names the format (default: from the suffix, :data:`SUFFIXES`); ``delimiter`` is the CSV's. For messages
    only: ``n_grid``, the output grid a row cap was derived from (``comparisons.core.inputs.max_rows``), and
    ``roles``, what each wanted column is mapped to (a missing column is named with it).
    """
    from comparisons.external.formats.base import wanted_list

    path = Path(path)
    kind = format_of(path, fmt)
    columns = wanted_list(wanted)
    common = {"wanted": columns, "max_rows": int(max_rows), "n_grid": n_grid, "roles": roles}
    if kind == "csv":
        from comparisons.external.formats import delimited

        return delimited.read(path, delimiter=delimiter, **common)
    if kind == "parquet":
        from comparisons.external.formats import parquet

        return parquet.read(path, **common)
    if kind == "mat":
        from comparisons.external.formats import matlab

        return matlab.read(path, **common)
    if kind == "npz":
        from comparisons.external.formats import npz

        return npz.read(path, **common)
    from comparisons.external.formats import aem

    return aem.read(path, fmt=kind, **common)
