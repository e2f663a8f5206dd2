"""The readers of other tools' file formats (``comparisons.external.formats``, ``docs/external/formats.md``).

Every format is read from a file written by an independent writer (``scipy.io.savemat``, ``h5py`` laid out as
MATLAB lays out a v7.3 file, ``numpy.savez``, AEM text laid out as the CCSDS blue books' examples, files MATLAB itself
wrote that scipy ships for its own tests) and must give back the numbers written, exactly (every writer here stores
float64 exactly, and AEM text is written with ``repr``, which round-trips). Every refusal is checked by its message,
and the bounds are shown to hold before anything is loaded (the loader patched to fail if it is called).
"""

from __future__ import annotations

import datetime as dt
import struct
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from comparisons.core.inputs import max_rows
from comparisons.external.formats import FormatError, read_table

SCIPY_DATA = Path(__import__("scipy").__file__).parent / "io" / "matlab" / "tests" / "data"
N = 50
T = np.linspace(0.0, 4.9, N)
VALUES = np.column_stack([np.sin(T), np.cos(T), T**2])


def read(path: Path, wanted=None, rows: int = 1000, **kw):
    return read_table(path, wanted=wanted, max_rows=rows, **kw)


# --------------------------------------------------------------------------- CSV and Parquet: as before
def _message(path: Path, wanted: list[str], n_grid: int, delimiter: str = ",") -> str | None:
    """The reader's refusal of ``path`` (None: read), with the roles a map of t_s = time, pitch_rad = pitch gives."""
    try:
        read_table(path, wanted=wanted, max_rows=max_rows(n_grid), delimiter=delimiter, n_grid=n_grid,
                   roles={"time": "t_s", "pitch": "pitch_rad"})  # fmt: skip
    except FormatError as exc:
        return str(exc).replace(str(path), "PATH")
    return None


CSV_CASES = {
    "duplicate": "time,pitch,pitch\n0,1,2\n",
    "absent": "time,roll\n0,1\n",
    "text cell": "time,pitch\n0,1\n1,abc\n",
    "nan text": "time,pitch\n0,nan\n1,2\n",
    "too many rows": "time,pitch\n" + "0,1\n" * 1100,
    "too large": "time,pitch\n0," + "7" * 6_000_000 + "\n",
    "fine": "time,pitch\n0,1\n1,2\n",
}


#: the former reader's messages (comparisons.external.tables, before the formats package), character for character
CSV_MESSAGES = {
    "duplicate": "PATH: the column 'pitch' appears twice: which one is meant is not clear",
    "absent": "PATH: no column 'pitch' (mapped to pitch_rad); it has 'time', 'roll'",
    "text cell": "PATH: column 'pitch', row 2: 'abc' is not a number",
    "nan text": None,
    "too many rows": "PATH: more than 1010 rows, the scenario's output grid has 5 times: not a trajectory of it",
    "too large": "PATH: 6000014 bytes, more than the 5185536 a trajectory file may have (a CSV of the scenario's "
    "5-time grid: at most 1010 rows)",
    "fine": None,
}


@pytest.mark.parametrize("case", list(CSV_CASES))
def test_csv_reads_and_refuses_as_the_former_reader(tmp_path, case):
    """Moved, not changed: for each CSV (fine, or refused for a repeated name, an absent column, a text cell, too
    many rows, too many bytes) the reader's message is the former reader's (pinned when it was compared with it
    character for character, before that reader was removed)."""
    path = tmp_path / "theirs.csv"
    path.write_text(CSV_CASES[case])
    assert _message(path, ["time", "pitch"], n_grid=5) == CSV_MESSAGES[case]


def test_csv_values_and_semicolon_delimiter(tmp_path):
    """The numbers written (``repr``) come back with another delimiter, to pandas' default float parser's accuracy
    (a few ulps, 1e-14 relative: the former reader's, kept), NaN spelled out is NaN; ``names`` lists every header
    name."""
    path = tmp_path / "t.csv"
    path.write_text("a;b;c\n" + "".join(f"{x!r};{y!r};nan\n" for x, y in VALUES[:, :2].tolist()))
    t = read(path, ["b", "a", "c"], delimiter=";")
    assert t.names == ("a", "b", "c") and t.format == "csv"
    np.testing.assert_allclose(t.columns["a"], VALUES[:, 0], rtol=1e-14, atol=0)
    np.testing.assert_allclose(t.columns["b"], VALUES[:, 1], rtol=1e-14, atol=0)
    assert np.isnan(t.columns["c"]).all() and all(v.dtype == np.float64 for v in t.columns.values())


def test_parquet_as_the_former_reader(tmp_path):
    """Parquet: the values back exactly; the row cap (from the metadata, before loading) and a column of lists
    refused with the former reader's messages."""
    import pandas as pd

    good = tmp_path / "g.parquet"
    pd.DataFrame({"time": T, "pitch": VALUES[:, 0]}).to_parquet(good, index=False)
    np.testing.assert_array_equal(read(good, ["pitch"]).columns["pitch"], VALUES[:, 0])
    long = tmp_path / "long.parquet"
    pd.DataFrame({"time": np.arange(1100.0), "pitch": 0.0}).to_parquet(long, index=False)
    new = _message(long, ["time", "pitch"], n_grid=10)
    assert "1100 rows and 2 columns, more than a trajectory of the scenario's 10-time grid" in new
    lists = tmp_path / "l.parquet"
    pd.DataFrame({"time": [0.0, 1.0], "pitch": [[1.0], [2.0]]}).to_parquet(lists, index=False)
    new = _message(lists, ["time", "pitch"], n_grid=10)
    assert "column 'pitch', row 1: array([1.]) is not a number" in new


# --------------------------------------------------------------------------- MATLAB v5/v7 (scipy.io.savemat)
def _simulink_vars() -> dict:
    """What Simulink's To Workspace block writes, as scipy.io.savemat takes it: "Structure With Time" (one signal of
    width 3, with its dimensions, label, title and plot style, and the block's name), the same for two signals (a
    1x2 struct array ``signals``), and "Array" (the matrix, the time in ``tout``)."""
    one = {"time": T[:, None], "blockName": "model/To Workspace",
           "signals": {"values": VALUES, "dimensions": np.array([[3.0]]), "label": "attitude", "title": "",
                       "plotStyle": np.zeros((1, 3))}}  # fmt: skip
    sigs = np.zeros((1, 2), dtype=[("values", object), ("dimensions", object), ("label", object)])
    sigs[0, 0] = (VALUES[:, :2], np.array([[2.0]]), "angles")
    sigs[0, 1] = (VALUES[:, 2:3], np.array([[1.0]]), "tip")
    two = {"time": T[:, None], "signals": sigs, "blockName": "model/To Workspace1"}
    return {"simout": one, "simout1": two, "yout": VALUES, "tout": T[:, None], "row": T[None, :]}


@pytest.mark.parametrize("compressed", [False, True], ids=["v6", "v7"])
def test_mat_v5_struct_with_time_and_array(tmp_path, compressed):
    """scipy.io.savemat's file (uncompressed -v6, compressed -v7) read back exactly under MATLAB's names: fields
    dotted, a matrix's columns 1-based, a struct array's element, a column vector also as ``x(:,1)``, a row vector;
    the labels and the block's name reach the metadata."""
    import scipy.io

    path = tmp_path / "run.mat"
    scipy.io.savemat(path, _simulink_vars(), do_compression=compressed)
    wanted = ["simout.time", "simout.signals.values(:,1)", "simout.signals.values(:,3)",
              "simout1.signals(1).values(:,2)", "simout1.signals(2).values", "simout1.signals(2).values(:,1)",
              "yout(:,2)", "tout", "tout(:,1)", "row"]  # fmt: skip
    t = read(path, wanted)
    truth = [T, VALUES[:, 0], VALUES[:, 2], VALUES[:, 1], VALUES[:, 2], VALUES[:, 2], VALUES[:, 1], T, T, T]
    for name, expected in zip(wanted, truth):
        np.testing.assert_array_equal(t.columns[name], expected, err_msg=name)
    assert t.format == "mat-v5" and t.n_rows == N
    assert "simout.signals.values(:,2)" in t.names and "simout1.signals(1).values(:,1)" in t.names
    texts = t.metadata["texts"]
    assert texts["simout.signals.label"] == "attitude" and texts["simout1.signals(2).label"] == "tip"
    assert texts["simout.blockName"] == "model/To Workspace"
    everything = read(path)  # wanted=None: the columns of the longest arrays (the samples, not dimensions/labels)
    assert "simout.signals.dimensions" in everything.names and "simout.signals.dimensions" not in everything.columns
    assert len(everything.columns) == 13 and everything.n_rows == N


def test_mat_refusals_name_the_variable(tmp_path):
    """A 3-D signal, text, a complex array, a column past the matrix's last, a matrix asked whole, an absent name,
    too many rows, and a MATLAB v4 file: each refused by a message naming the variable and why."""
    import scipy.io

    path = tmp_path / "r.mat"
    scipy.io.savemat(path, {**_simulink_vars(), "cube": np.zeros((2, 3, 4)), "z": np.ones((N, 1)) * 1j})
    cases = {
        "cube": "cube is a 3-D array (2x3x4): a matrix signal; reshape it to a vector",
        "simout.blockName": "simout.blockName is text (char): not a column",
        "z": "z is complex: not a column",
        "yout(:,4)": "no column 'yout(:,4)': yout is 50x3, its columns are yout(:,1) .. yout(:,3)",
        "yout": "no column 'yout': yout is 50x3, its columns are yout(:,1) .. yout(:,3)",
        "nothing": "no column 'nothing' (mapped to pitch_rad); it has 'simout.time', ",
    }
    for column, message in cases.items():
        with pytest.raises(FormatError, match=None) as info:
            read(path, [column], roles={"nothing": "pitch_rad"})
        assert message in str(info.value) and str(path) in str(info.value), column
    with pytest.raises(FormatError, match=r"simout\.time \(50x1\) has 50 rows, more than a trajectory of the "
                                          r"scenario's 10-time grid may have \(at most 20 rows"):  # fmt: skip
        read(path, ["simout.time"], rows=20, n_grid=10)
    v4 = tmp_path / "v4.mat"
    scipy.io.savemat(v4, {"x": T[:, None]}, format="4")
    with pytest.raises(FormatError, match="not a MATLAB v5, v7 or v7.3 .mat file \\(a v4 file\\? save it with -v7\\)"):
        read(v4, ["x"])


# a version 5 file written byte by byte (the MAT-file format's layout), for what scipy cannot write
def _element(mdtype: int, data: bytes) -> bytes:
    return struct.pack("<II", mdtype, len(data)) + data + b"\0" * (-len(data) % 8)


def _mat_header() -> bytes:
    return b"MATLAB 5.0 MAT-file, written by test_formats".ljust(116) + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"


def _numeric(name: bytes, shape: tuple[int, ...], data: bytes, mx: int = 6, mi: int = 9) -> bytes:
    body = _element(6, struct.pack("<II", mx, 0)) + _element(5, struct.pack(f"<{len(shape)}i", *shape))
    return _element(14, body + _element(1, name) + _element(mi, data))


def _opaque(name: bytes, cls: bytes) -> bytes:
    """An MCOS object as MATLAB saves one (a timeseries, a SimulationOutput): mxOPAQUE_CLASS flags, its name, the
    type system 'MCOS', its class, then a uint32 array of object ids."""
    ids = struct.pack("<6I", 0xDD000000, 2, 1, 1, 1, 1)
    body = _element(6, struct.pack("<II", 17, 0)) + _element(1, name) + _element(1, b"MCOS") + _element(1, cls)
    return _element(14, body + _numeric(b"", (6, 1), ids, mx=13, mi=6))


def test_mat_simulink_objects_refused_with_advice(tmp_path):
    """A Simulink timeseries (an opaque MCOS object, which scipy itself reads as MatlabOpaque: the bytes are laid
    out as MATLAB's) is refused naming the variable, its class and the To Workspace setting to choose; a readable
    array beside it still reads."""
    import scipy.io
    from scipy.io.matlab import MatlabOpaque

    path = tmp_path / "ts.mat"
    path.write_bytes(_mat_header() + _opaque(b"simout", b"timeseries")
                     + _numeric(b"tout", (N, 1), T.astype("<f8").tobytes()))  # fmt: skip
    # scipy reads it as MatlabOpaque (under the key 'None' before scipy 1.18, under its name since)
    assert any(isinstance(v, MatlabOpaque) for v in scipy.io.loadmat(path).values())
    for column in ("simout", "simout.Time", "simout.Data(:,1)"):
        with pytest.raises(FormatError) as info:
            read(path, [column])
        text = str(info.value)
        assert "simout is a MATLAB object of class 'timeseries', which scipy cannot read" in text, column
        assert "choose the save format 'Structure With Time' or 'Array'" in text
    np.testing.assert_array_equal(read(path, ["tout"]).columns["tout"], T)


def test_mat_files_matlab_wrote(tmp_path):
    """Files MATLAB itself wrote (scipy's test data): a struct's fields and text, a function handle and an inline
    object refused by name, a v7.3 file read through h5py to the same numbers as its v5 twin."""
    import scipy.io

    if not (SCIPY_DATA / "teststruct_7.4_GLNX86.mat").is_file():
        pytest.skip("this scipy ships no test data")
    t = read(SCIPY_DATA / "teststruct_7.4_GLNX86.mat", ["teststruct.doublefield"])
    # MATLAB's [sqrt(2) exp(1) pi]: its exp(1) is one ulp from numpy's e, hence the ulp of tolerance
    np.testing.assert_allclose(t.columns["teststruct.doublefield"], [np.sqrt(2), np.e, np.pi], rtol=2.3e-16, atol=0)
    assert t.metadata["texts"]["teststruct.stringfield"] == "Rats live on no evil star."
    with pytest.raises(FormatError, match="testfunc is a function handle, not data"):
        read(SCIPY_DATA / "testfunc_7.4_GLNX86.mat", ["testfunc"])
    with pytest.raises(FormatError, match="testobject is a MATLAB object of class 'inline'"):
        read(SCIPY_DATA / "testobject_7.4_GLNX86.mat", ["testobject"])
    pytest.importorskip("h5py")
    v73 = read(SCIPY_DATA / "testhdf5_7.4_GLNX86.mat", ["testdouble"])
    assert v73.format == "mat-v7.3"
    twin = scipy.io.loadmat(SCIPY_DATA / "testdouble_7.4_GLNX86.mat")["testdouble"].ravel()
    np.testing.assert_array_equal(v73.columns["testdouble"], twin)


def test_mat_header_of_1e8_rows_refused_unloaded(tmp_path, monkeypatch):
    """A compressed variable whose header declares 10^8 x 1 doubles (800 MB; the file is a few hundred bytes) is
    refused from its header: scipy's loader is never called, nothing near its size is allocated, and its data is
    never decompressed."""
    import tracemalloc
    import zlib

    import scipy.io

    inner = _element(6, struct.pack("<II", 6, 0)) + _element(5, struct.pack("<2i", 10**8, 1)) + _element(1, b"big")
    inner = struct.pack("<II", 14, len(inner) + 8 + 8 * 10**8) + inner + struct.pack("<II", 9, 8 * 10**8)
    blob = zlib.compress(inner)
    path = tmp_path / "big.mat"
    path.write_bytes(_mat_header() + struct.pack("<II", 15, len(blob)) + blob)
    monkeypatch.setattr(scipy.io, "loadmat", lambda *a, **k: pytest.fail("loadmat called"))
    tracemalloc.start()
    with pytest.raises(FormatError, match=r"the variable big is not read: big \(100000000x1\) has 100000000 rows"):
        read(path, ["big"], rows=1000)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 10 * 1024**2, peak


# --------------------------------------------------------------------------- MATLAB v7.3 (h5py, laid out as MATLAB)
def _matlab_class(obj, cls: str) -> None:
    obj.attrs["MATLAB_class"] = np.bytes_(cls.encode())


def _h5_array(parent, name: str, value: np.ndarray, cls: str = "double"):
    """An array as MATLAB v7.3 stores it: column-major, so HDF5 holds its transpose; its class as an attribute."""
    ds = parent.create_dataset(name, data=np.asarray(value).T)
    _matlab_class(ds, cls)
    return ds


def _h5_char(parent, name: str, text: str):
    ds = parent.create_dataset(name, data=np.array([[ord(c) for c in text]], dtype="<u2").T)
    _matlab_class(ds, "char")
    ds.attrs["MATLAB_int_decode"] = np.int32(2)
    return ds


def _h5_fields(group, names: list[str]) -> None:
    import h5py

    group.attrs.create("MATLAB_fields", [np.array(list(n), dtype="S1") for n in names],
                       dtype=h5py.vlen_dtype(np.dtype("S1")))  # fmt: skip


def write_mat73(path: Path) -> None:
    """A v7.3 file as MATLAB writes one: a 512-byte user block holding the MAT-file header text, version 0x0200
    and 'IM'; variables as datasets with MATLAB_class; a struct as a group (MATLAB_fields in MATLAB's order); a
    struct array as a group whose fields are reference datasets (one per element, dimensions reversed) into
    ``#refs#``; text as UTF-16 code units; a timeseries as an MCOS object (uint32 ids, MATLAB_object_decode = 3)."""
    import h5py

    with h5py.File(path, "w", userblock_size=512) as f:
        refs = f.create_group("#refs#")
        simout = f.create_group("simout")
        _matlab_class(simout, "struct")
        _h5_fields(simout, ["time", "signals", "blockName"])
        _h5_array(simout, "time", T[:, None])
        sig = simout.create_group("signals")
        _matlab_class(sig, "struct")
        _h5_fields(sig, ["values", "dimensions", "label"])
        _h5_array(sig, "values", VALUES)
        _h5_array(sig, "dimensions", np.array([[3.0]]))
        _h5_char(sig, "label", "attitude")
        _h5_char(simout, "blockName", "model/To Workspace")
        multi = f.create_group("simout1")
        _matlab_class(multi, "struct")
        _h5_fields(multi, ["time", "signals"])
        _h5_array(multi, "time", T[:, None])
        sigs = multi.create_group("signals")
        _matlab_class(sigs, "struct")
        _h5_fields(sigs, ["values", "label"])
        parts = [(VALUES[:, :2], "angles"), (VALUES[:, 2:3], "tip")]
        for field, make in (("values", lambda k: _h5_array(refs, f"v{k}", parts[k][0])),
                            ("label", lambda k: _h5_char(refs, f"l{k}", parts[k][1]))):  # fmt: skip
            targets = [make(k).ref for k in range(2)]
            # a struct array's field: one reference per element, the 1x2 dimensions reversed; no class of its own
            sigs.create_dataset(field, data=np.array(targets, dtype=h5py.ref_dtype).reshape(2, 1))
        _h5_array(f, "yout", VALUES)
        ts = f.create_dataset("ts", data=np.array([[0xDD000000, 2, 1, 1, 1, 1]], dtype="<u4").T)
        _matlab_class(ts, "timeseries")
        ts.attrs["MATLAB_object_decode"] = np.int32(3)
        big = f.create_dataset("big", shape=(1, 10**8), dtype="<f8", chunks=(1, 10**6), compression="gzip")
        _matlab_class(big, "double")  # declared 10^8 x 1, never written: a few kB on disk
        f.create_group("#subsystem#")
    header = (b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan  1 00:00:00 2024 HDF5 schema 1.00 ."
              .ljust(116) + b"\0" * 8 + struct.pack("<H", 0x0200) + b"IM")  # fmt: skip
    with path.open("r+b") as fh:
        fh.write(header.ljust(512, b"\0"))


def test_mat_v73_read_through_h5py(tmp_path, monkeypatch):
    """A v7.3 file (h5py, MATLAB's layout) read back exactly under the same names as v5; a timeseries refused with
    the advice; a dataset declaring 10^8 rows refused from its shape without reading it; without h5py, the named
    install hint."""
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "run73.mat"
    write_mat73(path)
    assert path.read_bytes()[512:520] == b"\x89HDF\r\n\x1a\n"
    wanted = ["simout.time", "simout.signals.values(:,3)", "simout1.signals(1).values(:,2)",
              "simout1.signals(2).values", "yout(:,1)"]  # fmt: skip
    t = read(path, wanted)
    for name, expected in zip(wanted, [T, VALUES[:, 2], VALUES[:, 1], VALUES[:, 2], VALUES[:, 0]]):
        np.testing.assert_array_equal(t.columns[name], expected, err_msg=name)
    assert t.format == "mat-v7.3"
    assert t.metadata["texts"]["simout.signals.label"] == "attitude"
    assert t.metadata["texts"]["simout1.signals(2).label"] == "tip"
    with pytest.raises(FormatError, match="ts is a MATLAB object of class 'timeseries', which scipy cannot read"):
        read(path, ["ts"])
    read_calls = []
    getitem = h5py.Dataset.__getitem__

    def spy(self, key):
        read_calls.append(self.name)
        return getitem(self, key)

    monkeypatch.setattr(h5py.Dataset, "__getitem__", spy)
    with pytest.raises(FormatError, match=r"big \(100000000x1\) has 100000000 rows .*at most 1000 rows"):
        read(path, ["big"])
    assert "/big" not in read_calls
    monkeypatch.undo()
    monkeypatch.setitem(sys.modules, "h5py", None)
    with pytest.raises(FormatError, match=r"a MATLAB v7.3 file \(HDF5\): reading it needs h5py \(pip install "
                                          r"'deploying-boom-xval\[formats\]'\)"):  # fmt: skip
        read(path, ["yout(:,1)"])


# --------------------------------------------------------------------------- NumPy .npz
@pytest.mark.parametrize("save", ["savez", "savez_compressed"])
def test_npz_names_and_values(tmp_path, save):
    """numpy.savez's archive read back exactly: a 1-D array by its name, a 2-D array's columns ``name[:,k]``
    (0-based); a scalar is no column; wanted=None gives the columns of the longest arrays."""
    path = tmp_path / "run.npz"
    getattr(np, save)(path, t=T, x=VALUES, flags=(T > 1.0), step=np.float64(0.1))
    t = read(path, ["t", "x[:,0]", "x[:,2]", "flags"])
    np.testing.assert_array_equal(t.columns["x[:,0]"], VALUES[:, 0])
    np.testing.assert_array_equal(t.columns["x[:,2]"], VALUES[:, 2])
    np.testing.assert_array_equal(t.columns["t"], T)
    np.testing.assert_array_equal(t.columns["flags"], (T > 1.0).astype(float))
    assert t.names == ("t", "x[:,0]", "x[:,1]", "x[:,2]", "flags") and t.format == "npz"
    assert set(read(path).columns) == set(t.names)
    with pytest.raises(FormatError, match=r"no column 'x': the array 'x' is a 2-D array \(50, 3\): its columns "
                                          r"are 'x\[:,0\]'"):  # fmt: skip
        read(path, ["x"])
    with pytest.raises(FormatError, match="no column 'step': the array 'step' is a 0-D array"):
        read(path, ["step"])


def test_npz_refusals_before_loading(tmp_path, monkeypatch):
    """An object array (pickle) and a text array refused by name; too many rows refused from the header with the
    array loader never called; a repeated member name refused; a member whose header and size disagree refused."""
    from numpy.lib import format as npy

    path = tmp_path / "o.npz"
    np.savez(path, t=T, obj=np.array([{"a": 1}, None], dtype=object), words=np.array(["a", "b"]))
    with pytest.raises(FormatError, match=r"the array 'obj' is an object array \(reading it needs pickle"):
        read(path, ["obj"])
    with pytest.raises(FormatError, match=r"the array 'words' is an array of text \(<U1\), not numbers"):
        read(path, ["words"])
    np.testing.assert_array_equal(read(path, ["t"]).columns["t"], T)  # the rest reads, no pickle touched
    monkeypatch.setattr(npy, "read_array", lambda *a, **k: pytest.fail("an array was loaded"))
    with pytest.raises(FormatError, match=r"the array 't' \(50,\) has 50 rows, more than a trajectory of the "
                                          r"scenario's 10-time grid may have \(at most 20 rows\)"):  # fmt: skip
        read(path, ["t"], rows=20, n_grid=10)
    monkeypatch.undo()
    twice = tmp_path / "twice.npz"
    with zipfile.ZipFile(twice, "w") as zf, pytest.warns(UserWarning):
        for _ in range(2):
            with zf.open("t.npy", "w") as fh:
                npy.write_array(fh, T)
    with pytest.raises(FormatError, match="the array 't' appears twice"):
        read(twice, ["t"])
    forged = tmp_path / "forged.npz"
    with zipfile.ZipFile(forged, "w") as zf, zf.open("t.npy", "w") as fh:
        npy.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (10**8,)})
        fh.write(T.tobytes())
    with pytest.raises(FormatError, match=r"its header says \(100000000,\) of <f8 \(800000000 bytes\), the archive "
                                          "holds 400 bytes of data: a damaged or forged member"):  # fmt: skip
        read(forged, ["t"])


def test_npz_zip_bomb_bounded_by_the_directory(tmp_path):
    """An archive whose zip directory declares 3 GiB uncompressed is refused from the directory alone, before any
    member is opened."""
    path = tmp_path / "bomb.npz"
    np.savez_compressed(path, t=T)
    blob = bytearray(path.read_bytes())
    cd = blob.rfind(b"PK\x01\x02")  # the central directory's entry: uncompressed size at offset 24
    blob[cd + 24 : cd + 28] = struct.pack("<I", 3 * 1024**3)
    path.write_bytes(bytes(blob))
    with pytest.raises(FormatError, match=r"3221225472 bytes uncompressed \(the zip directory\), more than the "
                                          r"2147483648 a trajectory file may have: not unpacked"):  # fmt: skip
        read(path, ["t"])


# --------------------------------------------------------------------------- AEM (CCSDS 504.0-B-1 and -B-2)
def _epoch(t0: dt.datetime, s: float) -> str:
    return (t0 + dt.timedelta(seconds=s)).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-2]


T0 = dt.datetime(1996, 11, 28, 21, 29, 7, 255500)
QUATS = np.array([[0.56748, 0.03146, 0.45689, 0.68427], [0.42319, -0.45697, 0.23784, 0.74533],
                  [-0.84532, 0.26974, -0.06532, 0.45652], [0.74563, -0.45375, 0.36875, 0.31964]])  # fmt: skip
SECONDS = [0.0, 2336.3, 2337.3, 99535.0]


def aem_kvn_v1(quaternion_type: str = "LAST", extra_meta: str = "", lines: list[str] | None = None) -> str:
    """The blue book's AEM example (504.0-B-1 figure 4-2's layout: Mars Global Surveyor, quaternions, scalar
    last), its epochs written from SECONDS."""
    if lines is None:
        order = [0, 1, 2, 3] if quaternion_type == "LAST" else [3, 0, 1, 2]
        lines = [f"{_epoch(T0, s)} " + " ".join(repr(q[i]) for i in order) for s, q in zip(SECONDS, QUATS.tolist())]
    return "\n".join([
        "CCSDS_AEM_VERS = 1.0", "CREATION_DATE = 2002-11-04T17:22:31", "ORIGINATOR = NASA/JPL", "",
        "META_START",
        "COMMENT This file was produced by M.R. Somebody, MSOO NAV/JPL, 2002 OCT 04.",
        "OBJECT_NAME          = MARS GLOBAL SURVEYOR", "OBJECT_ID            = 1996-062A",
        "CENTER_NAME          = mars barycenter", "REF_FRAME_A          = EME2000", "REF_FRAME_B          = SC_BODY_1",
        "ATTITUDE_DIR         = A2B", "TIME_SYSTEM          = UTC",
        f"START_TIME           = {_epoch(T0, 0)}", f"STOP_TIME            = {_epoch(T0, SECONDS[-1])}",
        "ATTITUDE_TYPE        = QUATERNION", f"QUATERNION_TYPE      = {quaternion_type}", *extra_meta.splitlines(),
        "INTERPOLATION_METHOD = hermite", "INTERPOLATION_DEGREE = 7", "META_STOP", "",
        "DATA_START", *lines, "DATA_STOP", "",
    ])  # fmt: skip


def test_aem_kvn_v1_quaternions(tmp_path):
    """The blue book's quaternion AEM, scalar last and scalar first: Q1..QC back exactly whatever the order written;
    EPOCH is the seconds since the first epoch (an independent truth: the datetimes the epochs were written from,
    across midnight); the metadata says what the numbers are."""
    for qtype in ("LAST", "FIRST"):
        path = tmp_path / f"mgs_{qtype}.aem"
        path.write_text(aem_kvn_v1(qtype))
        t = read(path)
        assert t.names == ("EPOCH", "Q1", "Q2", "Q3", "QC") and t.format == "aem-kvn"
        np.testing.assert_allclose(t.columns["EPOCH"], SECONDS, rtol=0, atol=1e-9)  # 1e-9 s: float64 of 1e5 s
        for k, c in enumerate(("Q1", "Q2", "Q3", "QC")):
            np.testing.assert_array_equal(t.columns[c], QUATS[:, k], err_msg=f"{qtype} {c}")
        m = t.metadata
        assert (m["attitude_type"], m["quaternion_type"], m["direction"]) == ("QUATERNION", qtype, "A2B")
        assert (m["ref_frame_a"], m["ref_frame_b"], m["time_system"]) == ("EME2000", "SC_BODY_1", "UTC")
        assert m["first_epoch"] == "1996-11-28T21:29:07.2555" and m["rates"] == () and m["segments"] == 1


TRMM = """CCSDS_AEM_VERS\t= 1.0
COMMENT   AEM Implementation Test
CREATION_DATE\t= 2007-10-03T13:25:00
ORIGINATOR\t= GSFC

META_START
OBJECT_NAME\t\t= TRMM
OBJECT_ID\t\t= 1997-009A
CENTER_NAME\t\t= EARTH
REF_FRAME_A\t\t= SC_BODY
REF_FRAME_B\t\t= LVLH
ATTITUDE_DIR\t\t= B2A
TIME_SYSTEM\t\t= TOD
START_TIME\t\t= 2003-062T12:00:00.0
STOP_TIME\t\t= 2003-063T00:00:00.5
ATTITUDE_TYPE\t\t= EULER_ANGLE/RATE
EULER_ROT_SEQ\t\t= 321
RATE_FRAME\t\t= REF_FRAME_A
META_STOP

DATA_START
2003-062T12:00:00.500  0.01626368 -0.01791928  0.00945166  0.00008895 -0.00031400  0.00003118
2003-062T12:00:01.000  0.01626462 -0.01791804  0.00944837  0.00008895 -0.00031403  0.00003118
2003-062T23:59:59.500  0.01626556 -0.01791682  0.00944509  0.00008895 -0.00031406  0.00003118
2003-063T00:00:00.500  0.01626649 -0.01791560  0.00944180  0.00008895 -0.00031408  0.00003118
DATA_STOP
"""


def test_aem_kvn_v1_euler_angles_and_rates(tmp_path):
    """Euler angles with rates (the layout of the GSFC TRMM test message: tabs, day-of-year epochs, sequence 321,
    attitude B2A): ANGLE_1..3 in the sequence's order, RATE_1..3, the sequence as axes (ZYX); EPOCH across a day
    boundary in day-of-year form (truth: 2003-062 is March 3, by datetime)."""
    path = tmp_path / "trmm.kvn"
    path.write_text(TRMM)
    t = read(path)
    assert t.names == ("EPOCH", "ANGLE_1", "ANGLE_2", "ANGLE_3", "RATE_1", "RATE_2", "RATE_3")
    start = dt.datetime(2003, 3, 3, 12, 0, 0, 500000)
    truth = [(dt.datetime(2003, 3, d, h, m, s, us) - start).total_seconds()
             for d, h, m, s, us in ((3, 12, 0, 0, 500000), (3, 12, 0, 1, 0), (3, 23, 59, 59, 500000),
                                    (4, 0, 0, 0, 500000))]  # fmt: skip
    np.testing.assert_allclose(t.columns["EPOCH"], truth, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(t.columns["ANGLE_3"], [0.00945166, 0.00944837, 0.00944509, 0.00944180])
    np.testing.assert_array_equal(t.columns["RATE_2"], [-0.00031400, -0.00031403, -0.00031406, -0.00031408])
    m = t.metadata
    assert (m["euler_rot_seq"], m["direction"], m["rate_frame"]) == ("ZYX", "B2A", "REF_FRAME_A")
    assert (
        m["units"]["ANGLE_1"] == "deg"
        and m["units"]["RATE_1"] == "deg/s"
        and m["first_epoch"] == "2003-03-03T12:00:00.5"
    )


AEM_V2 = """CCSDS_AEM_VERS = 2.0
CREATION_DATE = 2021-04-15T13:31:24.0
ORIGINATOR = TEST
META_START
OBJECT_NAME = SAT
OBJECT_ID = 2020-012A
REF_FRAME_A = EME2000
REF_FRAME_B = SC_BODY_1
TIME_SYSTEM = TAI
START_TIME = 2021-04-15T13:31:20.0
STOP_TIME = 2021-04-15T13:31:21.0
ATTITUDE_TYPE = QUATERNION/ANGVEL
ANGVEL_FRAME = SC_BODY_1
META_STOP
DATA_START
{lines1}
DATA_STOP
META_START
OBJECT_NAME = SAT
OBJECT_ID = 2020-012A
REF_FRAME_A = EME2000
REF_FRAME_B = SC_BODY_1
TIME_SYSTEM = TAI
START_TIME = 2021-04-15T13:31:21.5
STOP_TIME = 2021-04-15T13:31:22.0
ATTITUDE_TYPE = QUATERNION/ANGVEL
ANGVEL_FRAME = SC_BODY_1
META_STOP
DATA_START
{lines2}
DATA_STOP
"""
V2_ROWS = np.array([[0.1, 0.2, 0.3, 0.927361849549570, 0.01, -0.02, 0.03],
                    [0.11, 0.19, 0.31, 0.9229301165, 0.011, -0.021, 0.031],
                    [0.12, 0.18, 0.32, 0.91891240, 0.012, -0.022, 0.032],
                    [0.13, 0.17, 0.33, 0.9146584, 0.013, -0.023, 0.033]])  # fmt: skip
V2_EPOCHS = ["2021-04-15T13:31:20.0", "2021-04-15T13:31:21.0", "2021-04-15T13:31:21.5", "2021-04-15T13:31:22.0"]


def aem_v2_text() -> str:
    rows = [f"{e} " + " ".join(repr(x) for x in r) for e, r in zip(V2_EPOCHS, V2_ROWS.tolist())]
    return AEM_V2.format(lines1="\n".join(rows[:2]), lines2="\n".join(rows[2:]))


def test_aem_kvn_v2_two_segments(tmp_path):
    """Version 2.0 (504.0-B-2: scalar last, A2B by definition, ANGVEL_FRAME): two segments of one representation
    make one table; the columns back exactly."""
    path = tmp_path / "v2.aem"
    path.write_text(aem_v2_text())
    t = read(path)
    assert t.names == ("EPOCH", "Q1", "Q2", "Q3", "QC", "ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z")
    np.testing.assert_allclose(t.columns["EPOCH"], [0.0, 1.0, 1.5, 2.0], rtol=0, atol=1e-12)
    for k, c in enumerate(t.names[1:]):
        np.testing.assert_array_equal(t.columns[c], V2_ROWS[:, k], err_msg=c)
    m = t.metadata
    assert (m["aem_version"], m["quaternion_type"], m["direction"], m["rate_frame"]) == (
        "2.0",
        "LAST",
        "A2B",
        "SC_BODY_1",
    )
    assert m["rates"] == ("ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z") and m["segments"] == 2 and m["time_system"] == "TAI"


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_aem_kvn_refusals_name_the_line(tmp_path):
    """Each malformation refused naming its line: an unknown keyword, a keyword of the other version, a data line
    with a value too few, a value that is text, an epoch not after the one before, a spin attitude and an unknown
    attitude type, a missing QUATERNION_TYPE, second 60 of a day without a leap second, an epoch outside
    START..STOP, segments that disagree, a file that ends inside its data, an over-long line, more data lines than
    the cap."""
    base = aem_kvn_v1()
    epoch2 = _epoch(T0, SECONDS[1])
    cases = [
        (
            base.replace("INTERPOLATION_DEGREE = 7", "INTERPOLATION_DEGREE = 7\nFOO_BAR = 3"),
            "FOO_BAR",
            "FOO_BAR: not a keyword of an AEM 1.0 metadata",
        ),
        (
            base.replace("INTERPOLATION_DEGREE = 7", "INTERPOLATION_DEGREE = 7\nANGVEL_FRAME = SC_BODY_1"),
            "ANGVEL_FRAME",
            "ANGVEL_FRAME: not a keyword of an AEM 1.0 metadata",
        ),
        (
            base.replace(f" {float(QUATS[1, 3])!r}", ""),
            epoch2,
            f"3 values after the epoch; ATTITUDE_TYPE = QUATERNION (line {_line_of(base, 'ATTITUDE_TYPE')}) has 4: "
            "Q1 Q2 Q3 QC",
        ),
        (base.replace(repr(float(QUATS[1, 1])), "abc"), epoch2, "Q2 = 'abc' is not a number"),
        (
            base.replace(_epoch(T0, SECONDS[2]), _epoch(T0, 100.0)),
            _epoch(T0, 100.0),
            f"epoch {_epoch(T0, 100.0)} is not after the one before it (line {_line_of(base, epoch2)}: {epoch2})",
        ),
        (
            base.replace("ATTITUDE_TYPE        = QUATERNION", "ATTITUDE_TYPE        = SPIN"),
            "= SPIN",
            "ATTITUDE_TYPE = SPIN: a spin-stabilised attitude is not read",
        ),
        (
            base.replace("ATTITUDE_TYPE        = QUATERNION", "ATTITUDE_TYPE        = QUATERNION/ANGVEL"),
            "QUATERNION/ANGVEL",
            "ATTITUDE_TYPE = 'QUATERNION/ANGVEL': not an attitude type of AEM 1.0 that is read",
        ),
        (
            base.replace("QUATERNION_TYPE      = LAST\n", ""),
            "META_START",
            "no QUATERNION_TYPE: FIRST or LAST (where the scalar QC is) is required with ATTITUDE_TYPE = QUATERNION",
        ),
        (
            base.replace(f"STOP_TIME            = {_epoch(T0, SECONDS[-1])}", "STOP_TIME = 1996-11-30T23:59:60.0"),
            "STOP_TIME",
            "second 60 exists only in UTC, at 23:59:60 of a day ending in a leap second",
        ),
        (
            base.replace(f"START_TIME           = {_epoch(T0, 0)}", f"START_TIME = {_epoch(T0, 1.0)}"),
            _epoch(T0, 0) + " ",
            "lies outside its segment's START_TIME .. STOP_TIME",
        ),
        (base.split("DATA_STOP")[0], None, "the file ends where a data line or DATA_STOP belongs"),
        (base.replace("COMMENT This", "COMMENT " + "x" * 2000), "COMMENT", "longer than 1024 characters"),
    ]
    for k, (text, needle, message) in enumerate(cases):
        path = tmp_path / f"bad{k}.aem"
        path.write_text(text)
        with pytest.raises(FormatError) as info:
            read(path)
        where = f"{path}: line {_line_of(text, needle)}: " if needle else f"{path}: "
        assert str(info.value).startswith(where) and message in str(info.value), (k, str(info.value))
    v2 = aem_v2_text().replace("ANGVEL_FRAME = SC_BODY_1\nMETA_STOP\nDATA_START\n" + V2_EPOCHS[2],
                               "ANGVEL_FRAME = SC_BODY_2\nMETA_STOP\nDATA_START\n" + V2_EPOCHS[2])  # fmt: skip
    path = tmp_path / "disagree.aem"
    path.write_text(v2)
    with pytest.raises(FormatError, match=f"line {_line_of(v2, 'SC_BODY_2')}: this segment's ANGVEL_FRAME "
                                          r"\('SC_BODY_2'\) is not the first one's \('SC_BODY_1'\)"):  # fmt: skip
        read(path)
    path = tmp_path / "many.aem"
    path.write_text(base)
    third = _line_of(base, _epoch(T0, SECONDS[2]))
    with pytest.raises(FormatError, match=f"line {third}: more than 2 data lines, more than a trajectory of the "
                                          r"scenario's 1-time grid may have \(at most 2 rows\)"):  # fmt: skip
        read(path, rows=2, n_grid=1)


def test_aem_kvn_other_lines_bounded(tmp_path):
    """Lines that are not data lines (header, comments, blank lines) are bounded too: the 10 001st (here line 10 001:
    every line before it is one) is refused by its line, before the file is read on."""
    text = aem_kvn_v1().replace("META_START", "COMMENT x\n" * 10_001 + "META_START", 1)
    path = tmp_path / "comments.aem"
    path.write_text(text)
    with pytest.raises(FormatError, match="line 10001: more than 10000 lines that are not data lines"):
        read(path)


def aem_xml_v1() -> str:
    """The blue book's quaternion example as AEM/XML version 1.0 (NDM/XML 2.0.0, unqualified), scalar first in the
    metadata and QC first in each state, as CCSDS 505.0-B's examples write it."""
    states = "".join(
        f"""
        <attitudeState>
          <quaternionState>
            <EPOCH>{_epoch(T0, s)}</EPOCH>
            <quaternion>
              <QC>{q[3]!r}</QC>
              <Q1>{q[0]!r}</Q1>
              <Q2>{q[1]!r}</Q2>
              <Q3>{q[2]!r}</Q3>
            </quaternion>
          </quaternionState>
        </attitudeState>"""
        for s, q in zip(SECONDS, QUATS.tolist())
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<aem xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  xsi:noNamespaceSchemaLocation="http://sanaregistry.org/r/ndmxml_unqualified/ndmxml-2.0.0-master-2.0.xsd"
  id="CCSDS_AEM_VERS" version="1.0">
  <header>
    <CREATION_DATE>2002-11-04T17:22:31</CREATION_DATE>
    <ORIGINATOR>NASA/JPL</ORIGINATOR>
  </header>
  <body>
    <segment>
      <metadata>
        <OBJECT_NAME>MARS GLOBAL SURVEYOR</OBJECT_NAME>
        <OBJECT_ID>1996-062A</OBJECT_ID>
        <CENTER_NAME>mars barycenter</CENTER_NAME>
        <REF_FRAME_A>EME2000</REF_FRAME_A>
        <REF_FRAME_B>SC_BODY_1</REF_FRAME_B>
        <ATTITUDE_DIR>A2B</ATTITUDE_DIR>
        <TIME_SYSTEM>UTC</TIME_SYSTEM>
        <START_TIME>{_epoch(T0, 0)}</START_TIME>
        <STOP_TIME>{_epoch(T0, SECONDS[-1])}</STOP_TIME>
        <ATTITUDE_TYPE>QUATERNION</ATTITUDE_TYPE>
        <QUATERNION_TYPE>FIRST</QUATERNION_TYPE>
      </metadata>
      <data>{states}
      </data>
    </segment>
  </body>
</aem>
"""


def aem_xml_v2() -> str:
    """The version 2.0 twin of ``aem_v2_text`` in AEM/XML (NDM/XML 4.0.0): quaternionAngVel states."""

    def state(e, r):
        return f"""
        <attitudeState>
          <quaternionAngVel>
            <EPOCH>{e}</EPOCH>
            <quaternion><Q1>{r[0]!r}</Q1><Q2>{r[1]!r}</Q2><Q3>{r[2]!r}</Q3><QC>{r[3]!r}</QC></quaternion>
            <angVel><ANGVEL_X>{r[4]!r}</ANGVEL_X><ANGVEL_Y>{r[5]!r}</ANGVEL_Y><ANGVEL_Z>{r[6]!r}</ANGVEL_Z></angVel>
          </quaternionAngVel>
        </attitudeState>"""

    def segment(k):
        return f"""
    <segment>
      <metadata>
        <OBJECT_NAME>SAT</OBJECT_NAME>
        <OBJECT_ID>2020-012A</OBJECT_ID>
        <REF_FRAME_A>EME2000</REF_FRAME_A>
        <REF_FRAME_B>SC_BODY_1</REF_FRAME_B>
        <TIME_SYSTEM>TAI</TIME_SYSTEM>
        <START_TIME>{V2_EPOCHS[2 * k]}</START_TIME>
        <STOP_TIME>{V2_EPOCHS[2 * k + 1]}</STOP_TIME>
        <ATTITUDE_TYPE>QUATERNION/ANGVEL</ATTITUDE_TYPE>
        <ANGVEL_FRAME>SC_BODY_1</ANGVEL_FRAME>
      </metadata>
      <data>{"".join(state(V2_EPOCHS[i], V2_ROWS[i].tolist()) for i in (2 * k, 2 * k + 1))}
      </data>
    </segment>"""

    return f"""<?xml version="1.0" encoding="UTF-8"?>
<aem xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
  xsi:noNamespaceSchemaLocation="https://sanaregistry.org/r/ndmxml_unqualified/ndmxml-4.0.0-master-4.0.xsd"
  id="CCSDS_AEM_VERS" version="2.0">
  <header>
    <CREATION_DATE>2021-04-15T13:31:24.0</CREATION_DATE>
    <ORIGINATOR>TEST</ORIGINATOR>
  </header>
  <body>{segment(0)}{segment(1)}
  </body>
</aem>
"""


def test_aem_xml_equals_its_kvn_twin(tmp_path):
    """The same message in XML (through ccsds-ndm) and in KVN (through this package's own parser, an independent
    implementation) gives the same table, versions 1.0 and 2.0; the XML's scalar-first quaternion elements are
    named, so they come back as Q1..QC."""
    pytest.importorskip("ccsds_ndm")
    for xml, kvn in ((aem_xml_v1(), aem_kvn_v1("FIRST")), (aem_xml_v2(), aem_v2_text())):
        (tmp_path / "m.xml").write_text(xml)
        (tmp_path / "m.kvn").write_text(kvn)
        a, b = read(tmp_path / "m.xml"), read(tmp_path / "m.kvn")
        assert a.format == "aem-xml" and b.format == "aem-kvn" and a.names == b.names
        for c in a.names:
            np.testing.assert_array_equal(a.columns[c], b.columns[c], err_msg=c)
        for key in ("attitude_type", "direction", "ref_frame_a", "ref_frame_b", "rates", "first_epoch", "segments"):
            assert a.metadata[key] == b.metadata[key], key
    np.testing.assert_array_equal(read(tmp_path / "m.xml").columns["QC"], V2_ROWS[:, 3])


def test_aem_xml_v1_euler_angles_and_rates(tmp_path):
    """Version 1.0 XML Euler angles with rates (the GSFC TRMM test message's XML form: ``<rotationK angle=...>`` in
    the order of EULER_ROT_SEQ 321) give the table of its KVN twin; a rotation whose axis contradicts the sequence
    is refused naming its line."""
    pytest.importorskip("ccsds_ndm")
    rows = [line.split() for line in TRMM.split("DATA_START\n")[1].split("DATA_STOP")[0].strip().splitlines()]

    def state(r):
        angles = "".join(f'<rotation{k} angle="{a}_ANGLE" units="deg">{r[k]}</rotation{k}>' for k, a in
                         zip((1, 2, 3), "ZYX"))  # fmt: skip
        rates = "".join(f'<rotation{k} rate="{a}_RATE">{r[k + 3]}</rotation{k}>' for k, a in zip((1, 2, 3), "ZYX"))
        return (f"<attitudeState><eulerAngleRate><EPOCH>{r[0]}</EPOCH><rotationAngles>{angles}</rotationAngles>"
                f"<rotationRates>{rates}</rotationRates></eulerAngleRate></attitudeState>\n")  # fmt: skip

    xml = f"""<aem id="CCSDS_AEM_VERS" version="1.0">
<header><CREATION_DATE>2007-10-03T13:25:00</CREATION_DATE><ORIGINATOR>GSFC</ORIGINATOR></header>
<body><segment><metadata>
<OBJECT_NAME>TRMM</OBJECT_NAME><OBJECT_ID>1997-009A</OBJECT_ID><CENTER_NAME>EARTH</CENTER_NAME>
<REF_FRAME_A>SC_BODY</REF_FRAME_A><REF_FRAME_B>LVLH</REF_FRAME_B><ATTITUDE_DIR>B2A</ATTITUDE_DIR>
<TIME_SYSTEM>TOD</TIME_SYSTEM><START_TIME>2003-062T12:00:00.0</START_TIME><STOP_TIME>2003-063T00:00:00.5</STOP_TIME>
<ATTITUDE_TYPE>EULER_ANGLE/RATE</ATTITUDE_TYPE><EULER_ROT_SEQ>321</EULER_ROT_SEQ><RATE_FRAME>REF_FRAME_A</RATE_FRAME>
</metadata>
<data>
{"".join(state(r) for r in rows)}</data></segment></body></aem>
"""
    (tmp_path / "trmm.xml").write_text(xml)
    (tmp_path / "trmm.kvn").write_text(TRMM)
    a, b = read(tmp_path / "trmm.xml"), read(tmp_path / "trmm.kvn")
    assert a.names == b.names
    for c in a.names:
        np.testing.assert_array_equal(a.columns[c], b.columns[c], err_msg=c)
    assert (a.metadata["euler_rot_seq"], a.metadata["direction"]) == ("ZYX", "B2A")
    wrong = xml.replace('<rotation1 angle="Z_ANGLE"', '<rotation1 angle="X_ANGLE"', 1)
    (tmp_path / "wrong.xml").write_text(wrong)
    with pytest.raises(FormatError, match=f"line {_line_of(wrong, 'X_ANGLE')}: rotation1 is a X_ANGLE, "
                                          "EULER_ROT_SEQ says rotation 1 is about Z"):  # fmt: skip
        read(tmp_path / "wrong.xml")


def test_aem_xml_refusals(tmp_path, monkeypatch):
    """XML refused strictly: a DTD (entities) never parsed, text where a number belongs named by its line, a
    truncated file named by the line the parser stopped at (ccsds-ndm alone would recover it), too many states
    counted before the library parses; without ccsds-ndm the named install hint."""
    pytest.importorskip("ccsds_ndm")
    xml = aem_xml_v1()
    cases = [
        (
            xml.replace(
                '<?xml version="1.0" encoding="UTF-8"?>', '<?xml version="1.0"?>\n<!DOCTYPE aem [<!ENTITY q "0.5">]>'
            ).replace(f"<Q1>{float(QUATS[0, 0])!r}</Q1>", "<Q1>&q;</Q1>"),
            "an XML document type declaration (DTD or entities): not read",
        ),
        (xml.replace(f"<Q2>{float(QUATS[1, 1])!r}</Q2>", "<Q2>abc</Q2>"), "Q2 = 'abc' is not a number"),
        (xml[: xml.index("</data>") - 50], "not well-formed XML"),
    ]
    for k, (text, message) in enumerate(cases):
        path = tmp_path / f"bad{k}.xml"
        path.write_text(text)
        with pytest.raises(FormatError, match=None) as info:
            read(path)
        assert message in str(info.value), str(info.value)
    line = _line_of(cases[1][0], "<Q2>abc") - 6  # the attitudeState holding it
    assert f"line {line}: Q2" in str(pytest.raises(FormatError, read, tmp_path / "bad1.xml").value)
    (tmp_path / "ok.xml").write_text(xml)
    with pytest.raises(FormatError, match=r"the message \(4 attitudeState elements\) has 4 rows"):
        read(tmp_path / "ok.xml", rows=3)
    monkeypatch.setitem(sys.modules, "ccsds_ndm.ndm_xml_io", None)
    with pytest.raises(FormatError, match=r"an AEM in XML: reading it needs ccsds-ndm \(pip install"):
        read(tmp_path / "ok.xml")


# --------------------------------------------------------------------------- the entry point
def test_format_from_suffix_or_fmt(tmp_path):
    """The suffix chooses the reader (``.txt`` is CSV, ``.kvn`` AEM); ``fmt`` overrides it; an unknown suffix, an
    unknown format and a missing file are refused by name."""
    path = tmp_path / "run.dat"
    path.write_text("a,b\n1,2\n")
    np.testing.assert_array_equal(read(path, ["b"], fmt="csv").columns["b"], [2.0])
    with pytest.raises(FormatError, match=r"a trajectory file is one of \.csv, \.txt, \.parquet, \.mat, \.npz, "
                                          r"\.aem, \.kvn, \.xml, got '\.dat'"):  # fmt: skip
        read(path, ["b"])
    with pytest.raises(FormatError, match="format 'hdf': one of csv, parquet, mat"):
        read(path, ["b"], fmt="hdf")
    with pytest.raises(Exception, match="no such trajectory file"):
        read(tmp_path / "none.mat", ["x"])
    (tmp_path / "run.txt").write_text("a\n3\n")
    assert read(tmp_path / "run.txt", ["a"]).columns["a"].tolist() == [3.0]
