"""The CCSDS Attitude Ephemeris Message (AEM, CCSDS 504.0-B-1 "version 1.0" and 504.0-B-2 "version 2.0"), in its
KVN (text) and XML forms (``docs/external/formats.md``).

KVN is read by this module's own strict, bounded parser: ``ccsds-ndm`` 3.1.1, the maintained Python reader, gets
KVN AEM wrong (tested on the blue book's layout: a version 2.0 QUATERNION file fails with a KeyError, version 2.0
Euler angles come back empty, version 1.0 QUATERNION/RATE rates are dropped, and a data line missing a value is
taken with the value None), and it bounds nothing. XML is read by ``ccsds-ndm`` (the ``formats`` extra), after this
module has parsed the text strictly itself (well-formed, no DTD or entities, the state count bounded) and with
every value it returns checked here (a number that is text reaches the caller as a string otherwise).

Columns: ``EPOCH`` (seconds since the first epoch), then the data line's values under the standard's names:
``Q1 Q2 Q3 QC`` (whatever QUATERNION_TYPE says of the order in the file), ``Q1_DOT .. QC_DOT``, version 1.0's rates
``X_RATE Y_RATE Z_RATE`` (QUATERNION/RATE) and ``RATE_1 RATE_2 RATE_3`` (EULER_ANGLE/RATE, in the order of the
rotation sequence), Euler angles ``ANGLE_1 ANGLE_2 ANGLE_3`` in the order of EULER_ROT_SEQ (both versions; version
1.0 names them by axis, which repeats for a sequence like 313), version 2.0's ``ANGLE_1_DOT ..`` and ``ANGVEL_X
ANGVEL_Y ANGVEL_Z``. Angles in degrees, rates in degrees per second, as the standard writes them: a column map
converts (``unit = "deg"``). The attitude is not converted: the metadata says what the numbers mean.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from comparisons.core.inputs import MAX_TRAJECTORY_BYTES, quote, regular_file
from comparisons.external.formats.base import (
    FORMATS_EXTRA,
    FormatError,
    Table,
    grid_phrase,
    refuse_absent,
    too_many_rows,
)

#: the longest KVN line read (the standard sets none; a data line of nine 25-digit numbers is about 250)
MAX_LINE_CHARS = 1024
#: the most lines that are not data lines (header, metadata, comments, blank lines) a KVN file may have
MAX_OTHER_LINES = 10_000
#: bytes an XML attitude state may take on average (a version 1.0 eulerAngleRate, indented, is about 900)
XML_BYTES_PER_STATE = 8192
#: the most bytes of header, metadata and comments beside the data
HEADER_BYTES = 1024**2

#: the message versions read, and their keywords: header, metadata (ccsds 504.0-B-1 table 4-3, -B-2 table 4-3)
VERSIONS = ("1.0", "2.0")
HEADER_KEYS = {"1.0": ("COMMENT", "CREATION_DATE", "ORIGINATOR"),
               "2.0": ("COMMENT", "CREATION_DATE", "ORIGINATOR", "MESSAGE_ID")}  # fmt: skip
META_KEYS = {
    "1.0": ("COMMENT", "OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME_A", "REF_FRAME_B", "ATTITUDE_DIR",
            "TIME_SYSTEM", "START_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME", "STOP_TIME", "ATTITUDE_TYPE",
            "QUATERNION_TYPE", "EULER_ROT_SEQ", "RATE_FRAME", "INTERPOLATION_METHOD", "INTERPOLATION_DEGREE"),
    "2.0": ("COMMENT", "OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME_A", "REF_FRAME_B", "TIME_SYSTEM",
            "START_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME", "STOP_TIME", "ATTITUDE_TYPE", "EULER_ROT_SEQ",
            "ANGVEL_FRAME", "INTERPOLATION_METHOD", "INTERPOLATION_DEGREE"),
}  # fmt: skip
REQUIRED_META = {"1.0": ("OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B", "ATTITUDE_DIR", "TIME_SYSTEM",
                         "START_TIME", "STOP_TIME", "ATTITUDE_TYPE"),
                 "2.0": ("OBJECT_NAME", "OBJECT_ID", "REF_FRAME_A", "REF_FRAME_B", "TIME_SYSTEM", "START_TIME",
                         "STOP_TIME", "ATTITUDE_TYPE")}  # fmt: skip
#: what defines a segment's columns: every segment of one file must agree on these
DEFINING = ("REF_FRAME_A", "REF_FRAME_B", "ATTITUDE_DIR", "TIME_SYSTEM", "ATTITUDE_TYPE", "QUATERNION_TYPE",
            "EULER_ROT_SEQ", "RATE_FRAME", "ANGVEL_FRAME")  # fmt: skip

_Q = ("Q1", "Q2", "Q3", "QC")
_QDOT = ("Q1_DOT", "Q2_DOT", "Q3_DOT", "QC_DOT")
_ANGLES = ("ANGLE_1", "ANGLE_2", "ANGLE_3")
_ANGVEL = ("ANGVEL_X", "ANGVEL_Y", "ANGVEL_Z")
#: the columns of each attitude type read (canonical order), per version
COLUMNS: dict[str, dict[str, tuple[str, ...]]] = {
    "1.0": {"QUATERNION": _Q, "QUATERNION/DERIVATIVE": _Q + _QDOT,
            "QUATERNION/RATE": _Q + ("X_RATE", "Y_RATE", "Z_RATE"), "EULER_ANGLE": _ANGLES,
            "EULER_ANGLE/RATE": _ANGLES + ("RATE_1", "RATE_2", "RATE_3")},
    "2.0": {"QUATERNION": _Q, "QUATERNION/DERIVATIVE": _Q + _QDOT, "QUATERNION/ANGVEL": _Q + _ANGVEL,
            "EULER_ANGLE": _ANGLES, "EULER_ANGLE/DERIVATIVE": _ANGLES + ("ANGLE_1_DOT", "ANGLE_2_DOT", "ANGLE_3_DOT"),
            "EULER_ANGLE/ANGVEL": _ANGLES + _ANGVEL},
}  # fmt: skip
#: the attitude types the standard defines that are not read (spin-stabilised: no body attitude to compare)
NOT_READ = ("SPIN", "SPIN/NUTATION", "SPIN/NUTATION_MOM")
UNITS = {**{c: "1" for c in _Q}, **{c: "1/s" for c in _QDOT}, **{c: "deg" for c in _ANGLES}}
_AXES = {"1": "X", "2": "Y", "3": "Z"}
_K = (1, 2, 3)

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_CALENDAR = re.compile(r"(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2}(?:\.\d*)?)Z?")
_ORDINAL = re.compile(r"(\d{4})-(\d{3})T(\d{2}):(\d{2}):(\d{2}(?:\.\d*)?)Z?")
_KEY_VALUE = re.compile(r"([A-Z][A-Z0-9_]*)\s*=\s*(.*?)\s*")


@dataclass
class Segment:
    """One metadata block and its attitude states, each with the line it was read from."""

    line: int  # of META_START, or of <segment>
    meta: dict[str, tuple[str, int]] = field(default_factory=dict)  # KEY -> (value, line)
    epochs: list[tuple[str, int]] = field(default_factory=list)
    values: list[dict[str, float]] = field(default_factory=list)


@dataclass(frozen=True)
class Layout:
    """What a segment's metadata says its data lines hold."""

    attitude_type: str
    fields: tuple[str, ...]  # a KVN data line's values after the epoch, in their order
    columns: tuple[str, ...]  # canonical order
    euler_seq: str | None  # as letters ("ZYX")


# --------------------------------------------------------------------------- time
def offsets(epochs: Sequence[tuple[str, str]], time_system: str) -> tuple[np.ndarray, str]:
    """Seconds since the first of ``epochs`` ((text, where) pairs) and the first in ISO calendar form; calendar and
    relative epochs (a plain number of seconds, for MET, MRT or SCLK) not mixed. Calendar epochs are read and
    differenced by ``comparisons.external.times`` (UTC's leap seconds counted; any other system as a uniform
    scale), each refusal naming its line."""
    from comparisons.external.times import TimeError, epochs_to_seconds, iso_calendar, parse_epoch, uniform_or_utc

    relative = [bool(_NUMBER.fullmatch(text)) for text, _ in epochs]
    if any(relative) and not all(relative):
        k = relative.index(not relative[0])
        raise FormatError(f"{epochs[k][1]}: calendar and relative epochs mixed in one message")
    if relative[0]:
        values = np.array([float(text) for text, _ in epochs], dtype=np.float64)
        return values - values[0], epochs[0][0]
    scale = uniform_or_utc(time_system)
    try:
        parsed = [parse_epoch(text, where, scale) for text, where in epochs]
    except TimeError as exc:
        raise FormatError(str(exc)) from None
    texts = [text for text, _ in epochs]
    return epochs_to_seconds(texts, texts[0], time_system=scale), iso_calendar(*parsed[0])


def elapsed(epochs: Sequence[tuple[str, str]], time_system: str) -> tuple[np.ndarray, str]:
    """:func:`offsets`, every epoch after the one before it (the first that is not named by its line)."""
    t, iso0 = offsets(epochs, time_system)
    steps = np.diff(t)
    if not (steps > 0).all():
        k = int(np.argmax(~(steps > 0))) + 1
        before = epochs[k - 1][1].rsplit(": ", 1)[-1]  # its line
        raise FormatError(
            f"{epochs[k][1]}: epoch {epochs[k][0]} is not after the one before it ({before}: {epochs[k - 1][0]}): "
            "attitude states are in increasing time"
        )
    return t, iso0


# --------------------------------------------------------------------------- metadata
def _upper(meta: Mapping[str, tuple[str, int]], key: str) -> str | None:
    return meta[key][0].upper() if key in meta else None


def layout(version: str, seg: Segment, path: Path, kvn: bool = True) -> Layout:
    """The data line a segment's metadata declares, or FormatError naming the keyword and its line."""
    meta = seg.meta
    for key in REQUIRED_META[version]:
        if key not in meta:
            raise FormatError(f"{path}: line {seg.line}: the metadata block has no {key} (required by AEM {version})")
    att, line = meta["ATTITUDE_TYPE"]
    att = att.upper()
    types = COLUMNS[version]
    if att in NOT_READ:
        raise FormatError(
            f"{path}: line {line}: ATTITUDE_TYPE = {att}: a spin-stabilised attitude is not read (the suite compares "
            f"a body attitude); read are {', '.join(types)}"
        )
    if att not in types:
        raise FormatError(
            f"{path}: line {line}: ATTITUDE_TYPE = {quote(meta['ATTITUDE_TYPE'][0])}: not an attitude type of AEM "
            f"{version} that is read ({', '.join(types)})"
        )
    columns = types[att]
    fields = columns
    if version == "1.0":
        if meta["ATTITUDE_DIR"][0].upper() not in ("A2B", "B2A"):
            raise FormatError(f"{path}: line {meta['ATTITUDE_DIR'][1]}: ATTITUDE_DIR is A2B or B2A, got "
                              f"{quote(meta['ATTITUDE_DIR'][0])}")  # fmt: skip
        qt = _upper(meta, "QUATERNION_TYPE")
        if att.startswith("QUATERNION") and (kvn or qt is not None):  # XML names QC: the order needs no keyword
            if qt not in ("FIRST", "LAST"):
                where = (
                    f"line {meta['QUATERNION_TYPE'][1]}: QUATERNION_TYPE = {quote(meta['QUATERNION_TYPE'][0])}"
                    if qt
                    else f"line {seg.line}: no QUATERNION_TYPE"
                )
                raise FormatError(f"{path}: {where}: FIRST or LAST (where the scalar QC is) is required with "
                                  f"ATTITUDE_TYPE = {att}")  # fmt: skip
            if qt == "FIRST":  # QC Q1 Q2 Q3, and the derivatives in the same order
                fields = ("QC", "Q1", "Q2", "Q3") + (("QC_DOT", "Q1_DOT", "Q2_DOT", "Q3_DOT") if "DERIVATIVE" in att
                                                     else columns[4:])  # fmt: skip
    seq = None
    if att.startswith("EULER"):
        if "EULER_ROT_SEQ" not in meta:
            raise FormatError(f"{path}: line {seg.line}: no EULER_ROT_SEQ (required with ATTITUDE_TYPE = {att})")
        raw, at = meta["EULER_ROT_SEQ"]
        raw = raw.upper()
        if version == "1.0" and re.fullmatch(r"[123]{3}", raw):
            seq = "".join(_AXES[c] for c in raw)
        elif version == "2.0" and re.fullmatch(r"[XYZ]{3}", raw):
            seq = raw
        if seq is None or seq[0] == seq[1] or seq[1] == seq[2]:
            form = "three of 1, 2, 3 (e.g. 321)" if version == "1.0" else "three of X, Y, Z (e.g. ZYX)"
            raise FormatError(f"{path}: line {at}: EULER_ROT_SEQ = {quote(meta['EULER_ROT_SEQ'][0])}: {form}, "
                              "no axis twice in a row")  # fmt: skip
    return Layout(att, fields, columns, seq)


def describe(version: str, seg: Segment, lay: Layout) -> dict[str, Any]:
    """What the file declares of its attitude (``docs/external/formats.md``, "AEM")."""
    meta = {k: v for k, (v, _) in seg.meta.items() if k != "COMMENT"}
    rates = [c for c in lay.columns if c not in _Q + _ANGLES]
    if version == "1.0":
        direction = meta["ATTITUDE_DIR"].upper()
        rate_frame = meta.get("RATE_FRAME")
    else:  # 504.0-B-2: the attitude always rotates REF_FRAME_A into REF_FRAME_B, quaternions scalar last
        direction = "A2B"
        rate_frame = meta.get("ANGVEL_FRAME")
    scalar = None
    if lay.attitude_type.startswith("QUATERNION"):
        scalar = (meta.get("QUATERNION_TYPE", "").upper() or None) if version == "1.0" else "LAST"
    units = {c: UNITS.get(c, "deg/s") for c in lay.columns}
    return {
        "aem_version": version,
        "attitude_type": lay.attitude_type,
        "quaternion_type": scalar,  # where the file wrote QC (the columns are named, whatever the order)
        "direction": direction,  # A2B: the attitude rotates REF_FRAME_A into REF_FRAME_B
        "ref_frame_a": meta["REF_FRAME_A"],
        "ref_frame_b": meta["REF_FRAME_B"],
        "euler_rot_seq": lay.euler_seq,
        "rate_frame": rate_frame,
        "rates": tuple(rates),
        "units": units,
        "time_system": meta["TIME_SYSTEM"],
        "object_name": meta.get("OBJECT_NAME"),
        "object_id": meta.get("OBJECT_ID"),
        "center_name": meta.get("CENTER_NAME"),
        "interpolation_method": meta.get("INTERPOLATION_METHOD"),
        "interpolation_degree": meta.get("INTERPOLATION_DEGREE"),
    }


def assemble(path: Path, fmt: str, version: str, segments: list[Segment], wanted: Sequence[str] | None,
             roles: Mapping[str, str] | None) -> Table:  # fmt: skip
    """The table of a message's segments (which must agree on what their columns are), epochs checked."""
    if not segments:
        raise FormatError(f"{path}: no metadata block: not an attitude ephemeris")
    kvn = fmt == "aem-kvn"
    lay = layout(version, segments[0], path, kvn)
    first = segments[0].meta
    for seg in segments[1:]:
        layout(version, seg, path, kvn)
        for key in DEFINING:
            a, b = _upper(first, key), _upper(seg.meta, key)
            if a != b:
                at = seg.meta[key][1] if key in seg.meta else seg.line
                raise FormatError(
                    f"{path}: line {at}: this segment's {key} ({quote(b)}) is not the first one's ({quote(a)}): one "
                    "table holds one attitude representation; read the segments as files of their own"
                )
    time_system = first["TIME_SYSTEM"][0].upper()
    epochs: list[tuple[str, str]] = []
    for seg in segments:
        if not seg.epochs:
            raise FormatError(f"{path}: line {seg.line}: a segment without attitude states")
        (start, l0), (stop, l1) = seg.meta["START_TIME"], seg.meta["STOP_TIME"]
        ends = [(start, f"{path}: line {l0}"), (seg.epochs[0][0], f"{path}: line {seg.epochs[0][1]}"),
                (seg.epochs[-1][0], f"{path}: line {seg.epochs[-1][1]}"), (stop, f"{path}: line {l1}")]  # fmt: skip
        t_ends, _ = offsets(ends, time_system)
        for k in (1, 2):
            if not t_ends[0] <= t_ends[k] <= t_ends[3]:
                raise FormatError(f"{ends[k][1]}: epoch {ends[k][0]} lies outside its segment's START_TIME .. "
                                  f"STOP_TIME ({start} .. {stop})")  # fmt: skip
        epochs += [(text, f"{path}: line {line}") for text, line in seg.epochs]
    t, iso0 = elapsed(epochs, time_system)
    names = ("EPOCH", *lay.columns)
    values = [v for seg in segments for v in seg.values]
    data = {"EPOCH": t, **{c: np.array([v[c] for v in values], dtype=np.float64) for c in lay.columns}}
    meta = describe(version, segments[0], lay)
    meta.update({"first_epoch": iso0, "epoch_unit": "s", "segments": len(segments)})
    meta["units"] = {"EPOCH": "s", **meta["units"]}
    columns = list(names) if wanted is None else list(wanted)
    refuse_absent(path, columns, names, roles)
    return Table({c: data[c] for c in columns}, names, fmt, meta)


# --------------------------------------------------------------------------- KVN
def _lines(path: Path):
    """The file's lines (number, text stripped), each at most MAX_LINE_CHARS, read one at a time."""
    with path.open("rb") as fh:
        k = 0
        while True:
            raw = fh.readline(MAX_LINE_CHARS + 3)
            if not raw:
                return
            k += 1
            if len(raw.rstrip(b"\r\n")) > MAX_LINE_CHARS:
                raise FormatError(f"{path}: line {k}: longer than {MAX_LINE_CHARS} characters")
            try:
                yield k, raw.decode("utf-8").strip()
            except UnicodeDecodeError as exc:
                raise FormatError(f"{path}: line {k}: not UTF-8 text (byte {exc.start})") from None


def read_kvn(path: Path, *, wanted: Sequence[str] | None, max_rows: int, n_grid: int | None = None,
             roles: Mapping[str, str] | None = None) -> Table:  # fmt: skip
    """An AEM in KVN form, parsed strictly and bounded: line length and count, keywords of its version, the data
    lines' field counts and numbers, epochs increasing and inside their segment's span."""
    regular_file(path, "trajectory file", min(MAX_TRAJECTORY_BYTES, HEADER_BYTES + max_rows * MAX_LINE_CHARS))
    version: str | None = None
    header: dict[str, str] = {}
    segments: list[Segment] = []
    state = "start"  # start, header, meta, between (META_STOP .. DATA_START), data, after (DATA_STOP ..)
    seg: Segment | None = None
    lay: Layout | None = None
    n_data = n_other = 0
    for k, line in _lines(path):
        where = f"{path}: line {k}"
        if state != "data" or not line or line.startswith("COMMENT") or line == "DATA_STOP":
            n_other += 1
            if n_other > MAX_OTHER_LINES:
                raise FormatError(f"{where}: more than {MAX_OTHER_LINES} lines that are not data lines")
        if not line or line == "COMMENT" or line.startswith("COMMENT "):
            continue
        if state == "start":
            m = _KEY_VALUE.fullmatch(line)
            if not m or m.group(1) != "CCSDS_AEM_VERS":
                raise FormatError(f"{where}: an AEM begins with CCSDS_AEM_VERS = 1.0 or 2.0, got {quote(line)}")
            version = m.group(2)
            if version not in VERSIONS:
                raise FormatError(f"{where}: CCSDS_AEM_VERS = {quote(version)}: versions read are 1.0 and 2.0")
            state = "header"
            continue
        if line == "META_START":
            if state not in ("header", "after"):
                raise FormatError(f"{where}: META_START where {_expected(state)} belongs")
            seg = Segment(k)
            segments.append(seg)
            state = "meta"
            continue
        if state in ("header", "meta"):
            if state == "meta" and line == "META_STOP":
                lay = layout(version, seg, path)
                state = "between"
                continue
            m = _KEY_VALUE.fullmatch(line)
            if not m:
                raise FormatError(f"{where}: {quote(line)} is not a KEY = VALUE line ({_expected(state)})")
            key, value = m.groups()
            known = HEADER_KEYS[version] if state == "header" else META_KEYS[version]
            if key not in known:
                block = "header" if state == "header" else "metadata"
                raise FormatError(f"{where}: {key}: not a keyword of an AEM {version} {block} "
                                  f"(known: {', '.join(known[1:])})")  # fmt: skip
            target = header if state == "header" else seg.meta
            if key in target:
                raise FormatError(f"{where}: {key} given twice in one block")
            target[key] = value if state == "header" else (value, k)
            continue
        if state == "between":
            if line != "DATA_START":
                raise FormatError(f"{where}: {quote(line)} where DATA_START belongs")
            state = "data"
            continue
        if state == "data":
            if line == "DATA_STOP":
                state = "after"
                continue
            n_data += 1
            if n_data > max_rows:  # refused before it is read on
                raise FormatError(f"{where}: more than {max_rows} data lines{grid_phrase(n_grid)} (at most "
                                  f"{max_rows} rows)")  # fmt: skip
            seg.epochs.append((_data_line(line, lay, where, seg), k))
            continue
        raise FormatError(f"{where}: {quote(line)} after DATA_STOP: META_START (a new segment) or the end belongs")
    if state != "after":
        raise FormatError(f"{path}: the file ends where {_expected(state)} belongs")
    for key in ("CREATION_DATE", "ORIGINATOR"):
        if key not in header:
            raise FormatError(f"{path}: the header has no {key} (required)")
    table = assemble(path, "aem-kvn", version, segments, wanted, roles)
    table.metadata.update({"creation_date": header["CREATION_DATE"], "originator": header["ORIGINATOR"]})
    return table


def _expected(state: str) -> str:
    return {"start": "CCSDS_AEM_VERS", "header": "a header line or META_START", "meta": "a metadata line or META_STOP",
            "between": "DATA_START", "data": "a data line or DATA_STOP",
            "after": "META_START or the end"}[state]  # fmt: skip


def _data_line(line: str, lay: Layout, where: str, seg: Segment) -> str:
    """One data line's epoch (its text) and values (appended to the segment), its field count and numbers
    checked."""
    parts = line.split()
    if len(parts) - 1 != len(lay.fields):
        raise FormatError(
            f"{where}: {len(parts) - 1} values after the epoch; ATTITUDE_TYPE = {lay.attitude_type} (line "
            f"{seg.meta['ATTITUDE_TYPE'][1]}) has {len(lay.fields)}: {' '.join(lay.fields)}"
        )
    values: dict[str, float] = {}
    for name, text in zip(lay.fields, parts[1:]):
        if not _NUMBER.fullmatch(text):
            raise FormatError(f"{where}: {name} = {quote(text)} is not a number")
        values[name] = float(text)
    seg.values.append(values)
    return parts[0]


# --------------------------------------------------------------------------- XML
#: per version and attitude type: the library's state attribute, and where each column is in it (attribute paths)
_XML_STATES: dict[str, dict[str, tuple[str, dict[str, str]]]] = {
    "1.0": {
        "QUATERNION": ("quaternion_state", {c: f"quaternion.{c.lower()}" for c in _Q}),
        "QUATERNION/DERIVATIVE": ("quaternion_derivative", {**{c: f"quaternion.{c.lower()}" for c in _Q},
                                                            **{c: f"quaternion_rate.{c.lower()}" for c in _QDOT}}),
        "QUATERNION/RATE": ("quaternion_euler_rate", {**{c: f"quaternion.{c.lower()}" for c in _Q},
                                                      **{f"rate{k}": f"rotation_rates.rotation{k}" for k in _K}}),
        "EULER_ANGLE": ("euler_angle", {f"angle{k}": f"rotation_angles.rotation{k}" for k in _K}),
        "EULER_ANGLE/RATE": ("euler_angle_rate", {**{f"angle{k}": f"rotation_angles.rotation{k}" for k in _K},
                                                  **{f"RATE_{k}": f"rotation_rates.rotation{k}" for k in _K}}),
    },
    "2.0": {
        "QUATERNION": ("quaternion_ephemeris", {c: f"quaternion.{c.lower()}" for c in _Q}),
        "QUATERNION/DERIVATIVE": ("quaternion_derivative", {**{c: f"quaternion.{c.lower()}" for c in _Q},
                                                            **{c: f"quaternion_dot.{c.lower()}" for c in _QDOT}}),
        "QUATERNION/ANGVEL": ("quaternion_ang_vel", {**{c: f"quaternion.{c.lower()}" for c in _Q},
                                                     **{c: f"ang_vel.{c.lower()}" for c in _ANGVEL}}),
        "EULER_ANGLE": ("euler_angle", {c: c.lower() for c in _ANGLES}),
        "EULER_ANGLE/DERIVATIVE": ("euler_angle_derivative", {c: c.lower() for c in _ANGLES + (
            "ANGLE_1_DOT", "ANGLE_2_DOT", "ANGLE_3_DOT")}),
        "EULER_ANGLE/ANGVEL": ("euler_angle_ang_vel", {**{c: c.lower() for c in _ANGLES},
                                                       **{c: c.lower() for c in _ANGVEL}}),
    },
}  # fmt: skip


def _local(tag: object) -> str:
    """An element's name without its namespace."""
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _xml_tree(path: Path, blob: bytes, max_rows: int, n_grid: int | None):
    """The XML parsed strictly (no recovery, no DTD, no entities, no network), its attitude states counted."""
    from lxml import etree

    head = blob[:4096].lstrip()
    if b"<!DOCTYPE" in blob or b"<!ENTITY" in blob:
        raise FormatError(f"{path}: an XML document type declaration (DTD or entities): not read (an AEM has none)")
    if not head.startswith(b"<"):
        raise FormatError(f"{path}: not XML text")
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False,
                             remove_blank_text=False)  # fmt: skip
    try:
        root = etree.fromstring(blob, parser)
    except etree.XMLSyntaxError as exc:
        raise FormatError(f"{path}: line {exc.lineno}: not well-formed XML ({quote(exc.msg)})") from None
    if _local(root.tag) != "aem":
        raise FormatError(
            f"{path}: line {root.sourceline}: the root element is <{_local(root.tag)}>, an AEM's is <aem>"
            + (" (a combined NDM: write the AEM alone)" if _local(root.tag) == "ndm" else "")
        )
    n = sum(1 for el in root.iter() if _local(el.tag) == "attitudeState")
    if n > max_rows:
        raise too_many_rows(path, f"the message ({n} attitudeState elements)", n, max_rows, n_grid)
    return root


def _value(obj: Any, attr_path: str) -> Any:
    for part in attr_path.split("."):
        obj = getattr(obj, part, None)
        if obj is None:
            return None
    return obj


def _enum_text(value: Any) -> str | None:
    if value is None:
        return None
    return str(getattr(value, "value", value))


def read_xml(path: Path, *, wanted: Sequence[str] | None, max_rows: int, n_grid: int | None = None,
             roles: Mapping[str, str] | None = None) -> Table:  # fmt: skip
    """An AEM in XML form through ``ccsds-ndm``, after a strict bounded parse of its own; every value checked."""
    import warnings

    regular_file(path, "trajectory file", min(MAX_TRAJECTORY_BYTES, HEADER_BYTES + max_rows * XML_BYTES_PER_STATE))
    try:
        from ccsds_ndm.ndm_xml_io import NdmXmlIo
    except ImportError:
        raise FormatError(f"{path}: an AEM in XML: reading it needs ccsds-ndm ({FORMATS_EXTRA})") from None
    blob = path.read_bytes()
    root = _xml_tree(path, blob, max_rows, n_grid)
    version = root.get("version")
    if version not in VERSIONS:
        raise FormatError(f"{path}: line {root.sourceline}: <aem version={quote(version)}>: versions read are 1.0, 2.0")
    try:
        text = blob.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FormatError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a value it cannot convert stays text: checked below
            aem = NdmXmlIo().from_string(text)
    except Exception as exc:  # noqa: BLE001 - a third-party parser's errors, whatever their type, are the file's
        said = str(exc)[:300].replace("\n", " ")  # cut short: the library may quote the file
        raise FormatError(f"{path}: not a readable AEM {version} ({type(exc).__name__}: {said})") from None
    xml_segments = [el for el in root.iter() if _local(el.tag) == "segment"]
    lib_segments = list(getattr(getattr(aem, "body", None), "segment", None) or [])
    if len(lib_segments) != len(xml_segments):
        raise FormatError(f"{path}: {len(xml_segments)} segments in the text, {len(lib_segments)} read")
    segments = [_xml_segment(path, version, el, lib) for el, lib in zip(xml_segments, lib_segments)]
    table = assemble(path, "aem-xml", version, segments, wanted, roles)
    header = getattr(aem, "header", None)
    table.metadata.update({"creation_date": getattr(header, "creation_date", None),
                           "originator": getattr(header, "originator", None)})  # fmt: skip
    return table


def _xml_segment(path: Path, version: str, el: Any, lib: Any) -> Segment:
    """One segment: its metadata (with the lines of the text), its states' values checked to be numbers."""
    seg = Segment(el.sourceline)
    meta_el = next((c for c in el.iter() if _local(c.tag) == "metadata"), None)
    lines = {_local(c.tag): c.sourceline for c in (meta_el if meta_el is not None else [])}
    lib_meta = lib.metadata
    for key in META_KEYS[version][1:]:
        value = _enum_text(getattr(lib_meta, key.lower(), None))
        if value is not None:
            seg.meta[key] = (value, lines.get(key, seg.line))
    lay = layout(version, seg, path, kvn=False)
    states = [c for c in el.iter() if _local(c.tag) == "attitudeState"]
    lib_states = list(lib.data.attitude_state)
    if len(states) != len(lib_states):
        raise FormatError(f"{path}: line {seg.line}: {len(states)} attitude states in the text, {len(lib_states)} read")
    attr, paths = _XML_STATES[version][lay.attitude_type]
    for st_el, st in zip(states, lib_states):
        where = f"{path}: line {st_el.sourceline}"
        obj = getattr(st, attr, None)
        if obj is None:
            held = next((_local(c.tag) for c in st_el), "nothing")
            raise FormatError(f"{where}: an attitudeState holding <{held}>; ATTITUDE_TYPE = {lay.attitude_type} (line "
                              f"{seg.meta['ATTITUDE_TYPE'][1]}) says each holds its own kind")  # fmt: skip
        values: dict[str, float] = {}
        for name, attr_path in paths.items():
            item = _value(obj, attr_path)
            number = getattr(item, "value", item)
            if name.startswith("angle"):  # version 1.0 <rotationK angle="X_ANGLE">: in the order of EULER_ROT_SEQ
                k = int(name[-1])
                axis = _enum_text(getattr(item, "angle", None))
                if axis and lay.euler_seq and axis[0] != lay.euler_seq[k - 1]:
                    raise FormatError(f"{where}: rotation{k} is a {axis}, EULER_ROT_SEQ says rotation {k} is about "
                                      f"{lay.euler_seq[k - 1]}")  # fmt: skip
                name = f"ANGLE_{k}"
            elif name.startswith("rate"):  # version 1.0 QUATERNION/RATE: <rotationK rate="X_RATE">
                name = _enum_text(getattr(item, "rate", None)) or f"{'XYZ'[int(name[-1]) - 1]}_RATE"
            if isinstance(number, bool) or not isinstance(number, (int, float)):
                raise FormatError(f"{where}: {name} = {quote(number)} is not a number")
            if name in values:
                raise FormatError(f"{where}: {name} given twice")
            values[name] = float(number)
        missing = [c for c in lay.columns if c not in values]
        if missing:
            raise FormatError(f"{where}: no {missing[0]} in this attitude state")
        epoch = getattr(obj, "epoch", None)
        if not isinstance(epoch, str):
            raise FormatError(f"{where}: an attitude state without EPOCH")
        seg.epochs.append((epoch.strip(), st_el.sourceline))
        seg.values.append(values)
    return seg


def read(path: Path, *, wanted: Sequence[str] | None, max_rows: int, fmt: str = "aem",
         n_grid: int | None = None, roles: Mapping[str, str] | None = None) -> Table:  # fmt: skip
    """An AEM file: XML (``fmt="aem-xml"``, or a file whose text begins with ``<``) or KVN."""
    if fmt == "aem":
        regular_file(path, "trajectory file", MAX_TRAJECTORY_BYTES)
        with path.open("rb") as fh:
            start = fh.read(64).lstrip(b"\xef\xbb\xbf \t\r\n")
        fmt = "aem-xml" if start.startswith(b"<") else "aem-kvn"
    reader = read_xml if fmt == "aem-xml" else read_kvn
    return reader(path, wanted=wanted, max_rows=max_rows, n_grid=n_grid, roles=roles)
