"""A MATLAB ``.mat`` file: version 5 (``-v6``), 7 (``-v7``, the default: version 5 with compressed variables) read by
``scipy.io.loadmat``, and 7.3 (``-v7.3``: HDF5 with a 512-byte MATLAB header) read by ``h5py`` (the ``formats``
extra) (``docs/external/formats.md``).

Column names are MATLAB expressions: a variable ``tout``; a struct's fields dotted, ``simout.time``; a matrix's
columns 1-based, ``yout(:,2)`` (samples in rows, MATLAB's and Simulink's convention); an element of a struct array
``simout.signals(2).values(:,1)``. A column vector (n x 1) is the column ``x`` (``x(:,1)`` names it too), a row
vector (1 x n) the column ``x``. Simulink's To Workspace block writes "Structure With Time" (``simout.time``,
``simout.signals.values`` of (n, m), or ``simout.signals(k).values`` for several signals, each with ``.label`` and
``.dimensions``), "Structure" (the same without ``time``) or "Array" (``simout`` of (n, m), the time in ``tout``);
its "Timeseries" format, and ``Simulink.SimulationOutput``, are MATLAB objects scipy cannot read: refused by name.

Every read is bounded before it happens. Version 5/7: this module walks the file's element headers itself (sizes
and shapes, the compressed variables decompressed only as far as their headers, a compressed variable's data
skipped only once its declared size is within bounds), so an array whose header declares 10^8 rows is refused
unloaded; scipy then loads only the variables that hold a wanted column. Version 7.3: every dataset's shape is read
from HDF5 before any data, and only the wanted datasets are read.
"""

from __future__ import annotations

import math
import struct
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.core.inputs import MAX_COLUMNS, MAX_TRAJECTORY_BYTES, quote, regular_file
from comparisons.external.formats.base import (
    FORMATS_EXTRA,
    FormatError,
    Table,
    longest,
    one_length,
    refuse_absent,
    refuse_duplicates,
    too_many_rows,
)

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: the deepest nesting of structs and cells walked, and the most arrays and struct elements a file may hold
MAX_DEPTH = 32
MAX_NODES = 100_000
#: the most bytes decompressed while walking a version 7 file's headers (skipping the data it does not read)
MAX_WALK_BYTES = MAX_TRAJECTORY_BYTES
#: the longest text read into the metadata (a signal's label, a block's name)
MAX_TEXT_CHARS = 4096

#: MATLAB's numeric classes (mxCLASS ids of the version 5 format) and their item sizes
NUMERIC = {6: ("double", 8), 7: ("single", 4), 8: ("int8", 1), 9: ("uint8", 1), 10: ("int16", 2),
           11: ("uint16", 2), 12: ("int32", 4), 13: ("uint32", 4), 14: ("int64", 8), 15: ("uint64", 8)}  # fmt: skip
CLASSES = {1: "cell", 2: "struct", 3: "object", 4: "char", 5: "sparse", 16: "function_handle", 17: "opaque"}
#: version 5 data types (miINT8 ..) and their item sizes
MI_SIZES = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8, 16: 1, 17: 2, 18: 4}
MI_MATRIX, MI_COMPRESSED = 14, 15
NUMERIC_NAMES = {name for name, _ in NUMERIC.values()} | {"logical"}
OBJECT_ADVICE = (
    "which scipy cannot read: in Simulink's To Workspace block choose the save format 'Structure With Time' or "
    "'Array' (not 'Timeseries'), and turn off 'Single simulation output' (Configuration Parameters > Data "
    "Import/Export) so that the block's variable is saved as itself rather than inside a SimulationOutput"
)


class WalkLimit(FormatError):
    """A variable too large to list within MAX_WALK_BYTES or MAX_NODES: left unlisted unless it is wanted."""


@dataclass(frozen=True)
class Leaf:
    """One array of the file as its headers declare it."""

    expr: str  # the MATLAB expression that names it: simout.signals(2).values
    var: str  # the top-level variable it is in
    mclass: str  # double, single, ..., logical, char, cell, struct, or a MATLAB object's class
    shape: tuple[int, ...]  # MATLAB's dimensions
    nbytes: int  # what it takes in memory once loaded
    reason: str | None  # why it gives no columns (None: a numeric vector or matrix)
    locator: Any  # how to find it in what the loader returns (v5: steps; v7.3: the dataset's HDF5 name)

    def columns(self) -> list[str]:
        if self.reason is not None:
            return []
        if self.vector:
            return [self.expr]
        return [f"{self.expr}(:,{k})" for k in range(1, self.shape[1] + 1)]

    @property
    def vector(self) -> bool:
        return 1 in self.shape

    @property
    def rows(self) -> int:
        return math.prod(self.shape) if self.vector else self.shape[0]


def numeric_reason(shape: tuple[int, ...], complex_: bool = False) -> str | None:
    """Why a numeric array of ``shape`` gives no columns (None: it gives columns)."""
    if complex_:
        return "complex"
    if math.prod(shape) == 0:
        return f"empty ({'x'.join(map(str, shape))})"
    if len(shape) > 2:
        dims = "x".join(map(str, shape))
        return f"a {len(shape)}-D array ({dims}): a matrix signal; reshape it to a vector (Simulink: a Reshape block)"
    if 1 not in shape and shape[1] > MAX_COLUMNS:
        return f"a matrix of {shape[1]} columns, more than {MAX_COLUMNS}"
    return None


# --------------------------------------------------------------------------- version 5 and 7: the headers
class Source:
    """A bounded byte range of the file, read straight or through zlib, with the bytes decompressed counted."""

    def __init__(self, fh: Any, nbytes: int, compressed: bool, path: Path, expr: str, budget: list[int]):
        self.fh, self.left, self.path, self.expr, self.budget = fh, nbytes, path, expr, budget
        self.z = zlib.decompressobj() if compressed else None
        self.pos = 0

    def _more(self, want: int) -> bytes:
        if self.z is None:
            data = self.fh.read(min(want, self.left))
            self.left -= len(data)
        else:
            data = b""
            try:
                while len(data) < want:
                    if self.z.unconsumed_tail:
                        chunk = self.z.unconsumed_tail
                    elif self.left > 0:
                        chunk = self.fh.read(min(1 << 16, self.left))
                        self.left -= len(chunk)
                        if not chunk:
                            break
                    else:
                        break
                    data += self.z.decompress(chunk, want - len(data))
            except zlib.error as exc:
                raise FormatError(f"{self.path}: {self.expr}: compressed data damaged ({exc})") from None
            self.budget[0] += len(data)
            if self.budget[0] > MAX_WALK_BYTES:
                raise WalkLimit(f"{self.path}: {self.expr}: more than {MAX_WALK_BYTES} bytes uncompressed")
        self.pos += len(data)
        return data

    def read(self, n: int) -> bytes:
        out = bytearray()
        while len(out) < n:
            data = self._more(n - len(out))
            if not data:
                raise FormatError(f"{self.path}: {self.expr}: the file ends inside the variable (truncated)")
            out += data
        return bytes(out)

    def skip(self, n: int) -> None:
        if n < 0:
            raise FormatError(f"{self.path}: {self.expr}: an element larger than the one holding it (damaged)")
        if self.z is None:
            if n > self.left:
                raise FormatError(f"{self.path}: {self.expr}: the file ends inside the variable (truncated)")
            self.fh.seek(n, 1)
            self.left -= n
            self.pos += n
            return
        while n > 0:
            got = len(self.read(min(n, 1 << 20)))
            n -= got


class V5Walker:
    """The arrays of a version 5/7 file from its element headers (the MAT-file format's layout: a 128-byte header,
    then one miMATRIX element per variable, or one miCOMPRESSED element holding it)."""

    def __init__(self, path: Path, endian: str, max_rows: int, n_grid: int | None = None):
        self.path, self.e, self.max_rows = path, endian, max_rows
        self.more = f", more than a trajectory of the scenario's {n_grid}-time grid may have" if n_grid else ""
        self.nodes = 0
        self.budget = [0]
        self.current = ""  # the top-level variable being walked

    def tag(self, src: Source) -> tuple[int, int, bytes | None]:
        raw = src.read(8)
        first, second = struct.unpack(self.e + "II", raw)
        if first >> 16:  # the small data element format: the size in the upper half, the data in the next 4 bytes
            return first & 0xFFFF, first >> 16, raw[4 : 4 + (first >> 16)]
        return first, second, None

    def data(self, src: Source, nbytes: int, small: bytes | None, what: str) -> bytes:
        if small is not None:
            return small
        if nbytes > 1 << 20:
            raise FormatError(f"{self.path}: {src.expr}: {what} of {nbytes} bytes (damaged)")
        out = src.read(nbytes)
        src.skip(-nbytes % 8)
        return out

    def skip(self, src: Source, nbytes: int, small: bytes | None) -> None:
        if small is None:
            src.skip(nbytes + (-nbytes % 8))

    def text(self, src: Source, what: str) -> str:
        mdtype, nbytes, small = self.tag(src)
        raw = self.data(src, nbytes, small, what)
        return raw.rstrip(b"\0").decode("utf-8", errors="replace")

    def matrix(self, src: Source, expr: str, var: str, steps: tuple, depth: int, out: list[Leaf],
               note: str | None) -> str:  # fmt: skip
        """One miMATRIX element (tag included): its leaves appended to ``out``; returns its name."""
        mdtype, nbytes, small = self.tag(src)
        if mdtype != MI_MATRIX or small is not None:
            raise FormatError(f"{self.path}: {expr}: an element of type {mdtype} where an array belongs (damaged)")
        if nbytes == 0:  # an empty array (an empty cell's content, an unset field)
            out.append(Leaf(expr, var, "double", (0, 0), 0, note or "empty (0x0)", steps))
            return ""
        end = src.pos + nbytes
        name = self.body(src, expr, var, steps, depth, out, note, end)
        src.skip(end - src.pos)
        return name

    def body(self, src: Source, expr: str, var: str, steps: tuple, depth: int, out: list[Leaf],
             note: str | None, end: int) -> str:  # fmt: skip
        """An array's subelements: flags, dimensions, name, then its data (skipped) or its elements (walked)."""
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise WalkLimit(f"{self.path}: more than {MAX_NODES} arrays and struct elements")
        if depth > MAX_DEPTH:
            raise FormatError(f"{self.path}: {expr}: structs and cells nested more than {MAX_DEPTH} deep")
        _, nbytes, small = self.tag(src)
        flags, _nzmax = struct.unpack(self.e + "II", self.data(src, nbytes, small, "array flags")[:8])
        mc, complex_, logical = flags & 0xFF, bool(flags & 0x800), bool(flags & 0x200)
        if mc == 17:  # opaque (an MCOS object: timeseries, SimulationOutput, ...): its name, type system, class
            name = self.text(src, "a name")
            expr = expr or name
            self.current = self.current or name
            self.text(src, "a type system")
            cls = self.text(src, "a class name")
            out.append(Leaf(expr, var or name, cls, (1, 1), 0, f"a MATLAB object of class {cls!r}, {OBJECT_ADVICE}",
                            steps))  # fmt: skip
            return name
        _, nbytes, small = self.tag(src)
        raw = self.data(src, nbytes, small, "dimensions")
        if len(raw) % 4 or not 2 <= len(raw) // 4 <= 32:
            raise FormatError(f"{self.path}: {expr}: {len(raw) // 4} dimensions (damaged)")
        shape = tuple(struct.unpack(self.e + f"{len(raw) // 4}i", raw))
        if min(shape) < 0:
            raise FormatError(f"{self.path}: {expr}: dimensions {shape} (damaged)")
        name = self.text(src, "a name")
        if not expr:
            expr = var = self.current = name
        n = math.prod(shape)
        if mc in NUMERIC:
            cls, size = NUMERIC[mc]
            cls = "logical" if logical else cls
            leaf = Leaf(expr, var, cls, shape, n * size * (2 if complex_ else 1),
                        note or numeric_reason(shape, complex_), steps)  # fmt: skip
            too_big = (leaf.reason is None and leaf.rows > self.max_rows) or leaf.nbytes > MAX_TRAJECTORY_BYTES
            if too_big and var:  # (the unnamed __function_workspace__ is MATLAB's own, never read)
                # refused from its header: its data is neither decompressed nor loaded
                dims = "x".join(map(str, shape))
                raise WalkLimit(f"{self.path}: {expr} ({dims}) has {leaf.rows} rows{self.more} (at most "
                                f"{self.max_rows} rows, {MAX_TRAJECTORY_BYTES} bytes)")  # fmt: skip
            for part in ("real", "imag") if complex_ else ("real",):
                mdtype, nbytes, small = self.tag(src)
                if mdtype not in MI_SIZES or nbytes != n * MI_SIZES[mdtype]:
                    raise FormatError(f"{self.path}: {expr}: its {part} part holds {nbytes} bytes, its dimensions "
                                      f"{shape} say otherwise (damaged)")  # fmt: skip
                self.skip(src, nbytes, small)
            out.append(leaf)
        elif mc == 4:
            out.append(Leaf(expr, var, "char", shape, n * 4, note or "text (char)", steps))
        elif mc == 1:
            out.append(Leaf(expr, var, "cell", shape, 0, note or "a cell array", steps))
            for k in range(n):
                self.matrix(src, f"{expr}{{{k + 1}}}", var, (*steps, ("cell", k)), depth + 1, out,
                            note or "inside a cell array")  # fmt: skip
        elif mc == 2:
            _, nbytes, small = self.tag(src)
            raw = self.data(src, nbytes, small, "a field name length")
            (width,) = struct.unpack(self.e + "i", raw[:4])
            _, nbytes, small = self.tag(src)
            raw = self.data(src, nbytes, small, "field names")
            if width <= 0 or len(raw) % width or len(raw) // width > MAX_COLUMNS:
                raise FormatError(f"{self.path}: {expr}: field names of {len(raw)} bytes in {width}-byte slots")
            fields = [raw[i : i + width].split(b"\0", 1)[0].decode("utf-8", "replace")
                      for i in range(0, len(raw), width)]  # fmt: skip
            refuse_duplicates(self.path, [f"{expr}.{f}" for f in fields], "field")
            if n == 0:
                out.append(Leaf(expr, var, "struct", shape, 0, note or "an empty struct array", steps))
            for k in range(n):
                element = expr if n == 1 else f"{expr}({k + 1})"
                for f in fields:
                    self.matrix(src, f"{element}.{f}", var, (*steps, ("field", k, f)), depth + 1, out, note)
        else:
            cls = CLASSES.get(mc, f"class {mc}")
            if mc == 3:
                cls = self.text(src, "a class name")
                reason = f"a MATLAB object of class {cls!r}, {OBJECT_ADVICE}"
            elif mc == 16:
                reason = "a function handle, not data"
            else:
                reason = f"a {cls} array"
            out.append(Leaf(expr, var, cls, shape, 0, note or reason, steps))
        return name

    def walk(self) -> tuple[list[Leaf], dict[str, str]]:
        """Every array of the file, and the variables left unlisted (too large to list) with why."""
        leaves: list[Leaf] = []
        unlisted: dict[str, str] = {}
        size = self.path.stat().st_size
        with self.path.open("rb") as fh:
            fh.seek(128)
            k = 0
            while True:
                start = fh.tell()
                raw = fh.read(8)
                if not raw:
                    break
                k += 1
                if len(raw) < 8:
                    raise FormatError(f"{self.path}: variable {k}: the file ends inside its header (truncated)")
                mdtype, nbytes = struct.unpack(self.e + "II", raw)
                if mdtype not in (MI_MATRIX, MI_COMPRESSED) or start + 8 + nbytes > size:
                    raise FormatError(f"{self.path}: variable {k}: an element of type {mdtype} and {nbytes} bytes at "
                                      f"byte {start}, not a MATLAB variable (damaged or truncated)")  # fmt: skip
                if k > MAX_COLUMNS:
                    raise FormatError(f"{self.path}: more than {MAX_COLUMNS} variables")
                src = Source(fh, nbytes, mdtype == MI_COMPRESSED, self.path, f"variable {k}", self.budget)
                mine: list[Leaf] = []
                self.current = ""
                try:
                    if mdtype == MI_COMPRESSED:
                        self.matrix(src, "", "", (), 0, mine, None)
                    else:
                        self.body(src, "", "", (), 0, mine, None, nbytes)
                except WalkLimit as exc:
                    name = self.current or f"variable {k}"
                    unlisted[name] = str(exc).removeprefix(f"{self.path}: ")
                    mine = []
                leaves += [leaf for leaf in mine if leaf.var]  # the unnamed __function_workspace__ is MATLAB's own
                fh.seek(start + 8 + nbytes + (-nbytes % 8 if mdtype == MI_MATRIX else 0))
        return leaves, unlisted


def _navigate(value: Any, steps: tuple) -> Any:
    """The array at ``steps`` inside what ``scipy.io.loadmat`` returned for its variable (records, not squeezed)."""
    for step in steps:
        idx = np.unravel_index(step[1], value.shape, order="F")
        value = value[idx] if step[0] == "cell" else value[idx][step[2]]
    return value


def _load_v5(path: Path, leaves: list[Leaf], variables: list[str]) -> dict[str, np.ndarray]:
    """The arrays of ``leaves`` (all inside ``variables``), loaded by scipy, each checked against its header."""
    import scipy.io

    if not variables:  # (loadmat reads every variable when given none)
        return {}
    try:
        mat = scipy.io.loadmat(path, variable_names=variables, squeeze_me=False, struct_as_record=True,
                               chars_as_strings=False, verify_compressed_data_integrity=True)  # fmt: skip
    except (ValueError, TypeError, OSError, NotImplementedError, zlib.error, KeyError, IndexError) as exc:
        raise FormatError(
            f"{path}: not readable by scipy.io.loadmat ({type(exc).__name__}: {quote(str(exc))})"
        ) from None
    out: dict[str, np.ndarray] = {}
    for leaf in leaves:
        try:
            value = np.asarray(_navigate(mat[leaf.var], leaf.locator))
        except (KeyError, IndexError, ValueError, TypeError) as exc:
            raise FormatError(f"{path}: {leaf.expr}: not where its header says ({type(exc).__name__})") from None
        if value.shape != leaf.shape:
            raise FormatError(f"{path}: {leaf.expr}: read as {value.shape}, its header says {leaf.shape}")
        out[leaf.expr] = value
    return out


# --------------------------------------------------------------------------- version 7.3 (HDF5)
def _attr_text(obj: Any, name: str) -> str | None:
    value = obj.attrs.get(name)
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        value = value.tobytes() if value.dtype.kind == "S" else value.item()
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)


def _is_ref(dataset: Any) -> bool:
    """A dataset of HDF5 object references (a cell's contents, a struct array's fields)."""
    import h5py

    return h5py.check_dtype(ref=dataset.dtype) is h5py.Reference


class H5Walker:
    """The arrays of a version 7.3 file from its HDF5 structure (datasets' shapes and MATLAB_class attributes; a
    struct a group, a struct array a group of reference datasets into ``#refs#``), no data read."""

    def __init__(self, path: Path, h5: Any):
        self.path, self.h5 = path, h5
        self.nodes = 0

    def visit(self, obj: Any, expr: str, var: str, depth: int, out: list[Leaf]) -> None:
        import h5py

        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise FormatError(f"{self.path}: more than {MAX_NODES} arrays and struct elements")
        if depth > MAX_DEPTH:
            raise FormatError(f"{self.path}: {expr}: structs nested more than {MAX_DEPTH} deep (or a cycle)")
        cls = _attr_text(obj, "MATLAB_class")
        if isinstance(obj, h5py.Group):
            if cls not in (None, "struct"):
                out.append(Leaf(expr, var, cls, (1, 1), 0, f"a MATLAB object of class {cls!r}, {OBJECT_ADVICE}", None))
                return
            fields = self.fields(obj)
            refs = [obj[f] for f in fields if isinstance(obj[f], h5py.Dataset) and _is_ref(obj[f])
                    and _attr_text(obj[f], "MATLAB_class") != "cell"]  # fmt: skip
            if fields and len(refs) == len(fields):  # a struct array: each field one reference per element
                shape = tuple(reversed(refs[0].shape))
                n = math.prod(shape)
                if n > MAX_NODES or any(r.shape != refs[0].shape for r in refs):
                    raise FormatError(f"{self.path}: {expr}: a struct array of {n} elements, or of fields of "
                                      "differing shapes")  # fmt: skip
                table = {f: r[()].ravel() for f, r in zip(fields, refs)}  # MATLAB's column-major order, transposed
                for k in range(n):
                    element = expr if n == 1 else f"{expr}({k + 1})"
                    for f in fields:
                        try:
                            target = self.h5[table[f][k]]
                        except (ValueError, KeyError, TypeError) as exc:
                            raise FormatError(f"{self.path}: {element}.{f}: a broken reference ({exc})") from None
                        self.visit(target, f"{element}.{f}", var, depth + 1, out)
                return
            for f in fields:
                self.visit(obj[f], f"{expr}.{f}", var, depth + 1, out)
            return
        if not isinstance(obj, h5py.Dataset):
            return
        shape = tuple(int(n) for n in reversed(obj.shape))
        if obj.attrs.get("MATLAB_empty") is not None and int(np.asarray(obj.attrs["MATLAB_empty"]).ravel()[0]):
            out.append(Leaf(expr, var, cls or "double", (0, 0), 0, "empty", obj.name))
            return
        if cls == "function_handle":
            out.append(Leaf(expr, var, cls, shape, 0, "a function handle, not data", obj.name))
            return
        if _attr_text(obj, "MATLAB_object_decode") is not None or (
                cls is not None and cls not in NUMERIC_NAMES | {"char", "cell"}):  # fmt: skip
            out.append(Leaf(expr, var, cls, shape, 0, f"a MATLAB object of class {cls!r}, {OBJECT_ADVICE}", obj.name))
            return
        nbytes = math.prod(shape) * obj.dtype.itemsize
        if cls == "char":
            out.append(Leaf(expr, var, "char", shape, nbytes, "text (char)", obj.name))
        elif cls == "cell" or _is_ref(obj):
            out.append(Leaf(expr, var, "cell", shape, 0, "a cell array", obj.name))
        elif obj.dtype.names:
            out.append(Leaf(expr, var, cls or "double", shape, nbytes, "complex", obj.name))
        elif obj.dtype.kind not in "biuf":
            out.append(Leaf(expr, var, cls or str(obj.dtype), shape, nbytes, f"of type {obj.dtype}", obj.name))
        else:
            out.append(Leaf(expr, var, cls or "double", shape, nbytes, numeric_reason(shape), obj.name))

    def fields(self, group: Any) -> list[str]:
        """A struct's field names in MATLAB's order (its MATLAB_fields attribute), else HDF5's."""
        raw = group.attrs.get("MATLAB_fields")
        names = list(group.keys())
        if raw is None:
            return names
        try:
            ordered = [b"".join(np.asarray(f).astype("S1").ravel().tolist()).decode() for f in raw]
        except (TypeError, ValueError, UnicodeDecodeError):
            return names
        return [f for f in ordered if f in group] + [f for f in names if f not in ordered]

    def walk(self) -> tuple[list[Leaf], dict[str, str]]:
        out: list[Leaf] = []
        names = [n for n in self.h5.keys() if not n.startswith("#")]  # #refs#, #subsystem#: MATLAB's own
        if len(names) > MAX_COLUMNS:
            raise FormatError(f"{self.path}: more than {MAX_COLUMNS} variables")
        for name in names:
            self.visit(self.h5[name], name, name, 0, out)
        return out, {}


def _open_h5(path: Path):
    try:
        import h5py
    except ImportError:
        raise FormatError(f"{path}: a MATLAB v7.3 file (HDF5): reading it needs h5py ({FORMATS_EXTRA})") from None
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise FormatError(f"{path}: not readable as a MATLAB v7.3 (HDF5) file ({quote(str(exc))})") from None


def _load_h5(path: Path, h5: Any, leaves: list[Leaf]) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for leaf in leaves:
        try:
            value = np.asarray(h5[leaf.locator][()])
        except (OSError, KeyError, ValueError, TypeError) as exc:
            raise FormatError(f"{path}: {leaf.expr}: not readable ({type(exc).__name__}: {quote(str(exc))})") from None
        value = value.T  # HDF5 holds MATLAB's column-major array with its dimensions reversed
        if value.shape != leaf.shape:
            raise FormatError(f"{path}: {leaf.expr}: read as {value.shape}, its header says {leaf.shape}")
        out[leaf.expr] = value
    return out


# --------------------------------------------------------------------------- the reader
def mat_version(path: Path) -> tuple[str, str]:
    """("5", endian) for a version 5/6/7 file, ("7.3", "") for HDF5; else FormatError saying what it is."""
    with path.open("rb") as fh:
        head = fh.read(520)
    if head[512:520] == HDF5_SIGNATURE or head[:8] == HDF5_SIGNATURE:
        return "7.3", ""
    if len(head) >= 128 and head[126:128] in (b"IM", b"MI"):
        endian = "<" if head[126:128] == b"IM" else ">"
        (version,) = struct.unpack(endian + "H", head[124:126])
        if version == 0x0100:
            return "5", endian
        raise FormatError(f"{path}: a MAT-file of version word {version:#06x}, not 5, 7 or 7.3")
    raise FormatError(f"{path}: not a MATLAB v5, v7 or v7.3 .mat file (a v4 file? save it with -v7)")


def _resolve(path: Path, wanted: list[str], leaves: list[Leaf], unlisted: Mapping[str, str],
             of_column: Mapping[str, tuple[Leaf, int | None]]) -> dict[str, tuple[Leaf, int | None]]:  # fmt: skip
    """Each wanted column's array and column (None: a vector); an array that gives no columns, or a variable
    left unlisted, is refused by its reason."""
    by_expr = {leaf.expr: leaf for leaf in leaves}
    out = {}
    for c in wanted:
        if c in of_column:
            out[c] = of_column[c]
            continue
        base = c[: -len("(:,1)")] if c.endswith("(:,1)") else None
        if base in by_expr and by_expr[base].reason is None and by_expr[base].shape[1:] == (1,):
            out[c] = (by_expr[base], None)  # x(:,1) of a column vector x
            continue
        stem = c.split("(:,", 1)[0]
        if stem in by_expr and by_expr[stem].reason:
            raise FormatError(f"{path}: {stem} is {by_expr[stem].reason}: not a column")
        if stem in by_expr:
            leaf = by_expr[stem]
            hint = f"its columns are {stem}(:,1) .. {stem}(:,{leaf.shape[1]})" if not leaf.vector else "a vector"
            raise FormatError(f"{path}: no column {quote(c)}: {stem} is {'x'.join(map(str, leaf.shape))}, {hint}")
        owner = next((leaf for leaf in leaves if leaf.reason and c.startswith(leaf.expr + ".")), None)
        if owner is not None:
            raise FormatError(f"{path}: {owner.expr} is {owner.reason}: no column {quote(c)} in it")
        var = c.split(".", 1)[0].split("(", 1)[0].split("{", 1)[0]
        if var in unlisted:
            raise FormatError(f"{path}: the variable {var} is not read: {unlisted[var]}")
    return out


def _texts(path: Path, leaves: list[Leaf], loaded: Mapping[str, np.ndarray]) -> dict[str, str]:
    """The short texts beside the signals (a Simulink block's name, a signal's label), for the metadata."""
    out = {}
    for leaf in leaves:
        value = loaded.get(leaf.expr)
        if leaf.mclass == "char" and value is not None and value.size <= MAX_TEXT_CHARS:
            if value.dtype.kind in "iu":  # v7.3: UTF-16 code units
                text = "".join(chr(int(u)) for u in value.ravel(order="F"))
            else:
                text = "".join(str(ch) for ch in value.ravel(order="F"))
            out[leaf.expr] = text
    return out


def read(
    path: Path,
    *,
    wanted: Sequence[str] | None,
    max_rows: int,
    n_grid: int | None = None,
    roles: Mapping[str, str] | None = None,
) -> Table:
    """The wanted columns (all: None, those of the longest arrays) of a ``.mat`` file as floats, every array's shape
    checked against the row and column caps before it is loaded."""
    regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
    version, endian = mat_version(path)
    h5 = _open_h5(path) if version == "7.3" else None
    try:
        leaves, unlisted = (H5Walker(path, h5) if h5 is not None else V5Walker(path, endian, max_rows, n_grid)).walk()
        names = [c for leaf in leaves for c in leaf.columns()]
        if len(names) > MAX_COLUMNS:
            raise FormatError(f"{path}: {len(names)} columns, more than {MAX_COLUMNS}")
        refuse_duplicates(path, [leaf.expr for leaf in leaves], "variable")
        of_column = {c: (leaf, None if leaf.vector else k + 1)
                     for leaf in leaves for k, c in enumerate(leaf.columns())}  # fmt: skip
        if wanted is None:
            columns = longest({c: leaf.rows for c, (leaf, _) in of_column.items()})
        else:
            columns = list(wanted)
        chosen = _resolve(path, columns, leaves, unlisted, of_column)
        refuse_absent(path, [c for c in columns if c not in chosen], names, roles)
        # bounds before loading: every array of what is loaded (v5: whole variables; v7.3: the wanted datasets)
        if h5 is None:
            variables = list(dict.fromkeys(leaf.var for leaf, _ in chosen.values()))
            loading = [leaf for leaf in leaves if leaf.var in variables]
        else:
            variables = []
            loading = list({id(leaf): leaf for leaf, _ in chosen.values()}.values())
            loading += [leaf for leaf in leaves if leaf.mclass == "char" and leaf.var in
                        {x.var for x in loading} and leaf.nbytes <= 2 * MAX_TEXT_CHARS]  # fmt: skip
        total = 0
        for leaf in loading:
            if leaf.reason is None and leaf.rows > max_rows:
                raise too_many_rows(path, f"{leaf.expr} ({'x'.join(map(str, leaf.shape))})", leaf.rows, max_rows,
                                    n_grid)  # fmt: skip
            total += leaf.nbytes
        if total > MAX_TRAJECTORY_BYTES:
            raise FormatError(f"{path}: the variables {', '.join(variables) or 'read'} take {total} bytes loaded, "
                              f"more than {MAX_TRAJECTORY_BYTES}")  # fmt: skip
        wanted_leaves = [leaf for leaf in loading if leaf.reason is None or leaf.mclass == "char"]
        loaded = _load_h5(path, h5, wanted_leaves) if h5 is not None else _load_v5(path, wanted_leaves, variables)
    finally:
        if h5 is not None:
            h5.close()
    out: dict[str, np.ndarray] = {}
    for c in columns:
        leaf, k = chosen[c]
        value = loaded[leaf.expr]
        col = value.ravel(order="F") if k is None else value[:, k - 1]
        out[c] = np.ascontiguousarray(col, dtype=np.float64)
    one_length(path, out)
    meta: dict[str, Any] = {"mat_version": version}
    texts = _texts(path, leaves, loaded)
    if texts:
        meta["texts"] = texts
    skipped = {leaf.expr: leaf.reason for leaf in leaves if leaf.reason and leaf.mclass not in ("char",)}
    if skipped:
        meta["not_columns"] = skipped
    if unlisted:
        meta["unlisted"] = dict(unlisted)
    return Table(out, tuple(names), f"mat-v{version}", meta)
