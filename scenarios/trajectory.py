"""The trajectory schema every model emits and the comparisons consume.

A trajectory is a :class:`pandas.DataFrame`, one row per output time of the
scenario's grid, with the columns below (``docs/trajectory.md``) and
``df.attrs`` metadata (``scenario``, ``scenario_hash``, ``problem_hash``, ``origin``, ``model``,
``model_settings``, ``package_version``, ``wall_time_s``, ``n_booms``). Model-specific extra
columns carry the model's own prefix (``ModelSpec.column_prefix``, e.g. ``ref_``), which
the model names when it checks its trajectory (:func:`validate`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from scenarios.atomic import atomic_write_bytes
from scenarios.model_interface import package_version

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario

#: the largest trajectory file read (Parquet or CSV; 2e6 samples of ~60 double columns, uncompressed) and the largest
#: ``meta.json`` beside one (its attrs: a few kB)
MAX_FILE_BYTES = 2 * 1024**3
MAX_META_BYTES = 1024**2

#: column -> (unit, description); frames as in docs/conventions.md
BASE_COLUMNS: dict[str, tuple[str, str]] = {
    "t_s": ("s", "time since the start of the scenario"),
    "orbit_fraction": ("1", "t / orbital period"),
    "roll_rad": ("rad", "roll psi of the hub relative to the orbital frame"),
    "yaw_rad": ("rad", "yaw lambda of the hub relative to the orbital frame"),
    "pitch_rad": ("rad", "pitch phi of the hub relative to the orbital frame, unwrapped"),
    "omega_x_radps": ("rad/s", "inertial angular velocity of the hub, hub x component"),
    "omega_y_radps": ("rad/s", "inertial angular velocity of the hub, hub y component"),
    "omega_z_radps": ("rad/s", "inertial angular velocity of the hub, hub z component"),
    "H_x_Nms": ("N m s", "system angular momentum about the system CM, inertial X"),
    "H_y_Nms": ("N m s", "system angular momentum about the system CM, inertial Y"),
    "H_z_Nms": ("N m s", "system angular momentum about the system CM, inertial Z"),
}

BOOM_COLUMN_TEMPLATES: dict[str, tuple[str, str]] = {
    "boom{i}_length_m": ("m", "deployed length of boom i"),
    "boom{i}_tip_v_m": ("m", "tip deflection along boom y_i, relative to the undeformed boom line"),
    "boom{i}_tip_w_m": ("m", "tip deflection along boom z_i, relative to the undeformed boom line"),
}


#: what kind of quantity each column is (what its comparison floor and the detection tables group by): a column's
#: kind is looked up here, from the schema, never guessed from its name
COLUMN_KINDS: dict[str, str] = {
    "t_s": "time",
    "orbit_fraction": "time",
    **{c: "angle" for c in ("roll_rad", "yaw_rad", "pitch_rad")},
    **{f"omega_{a}_radps": "rate" for a in "xyz"},
    **{f"H_{a}_Nms": "angular momentum" for a in "xyz"},
}
BOOM_COLUMN_KINDS: dict[str, str] = {
    "boom{i}_length_m": "length",
    "boom{i}_tip_v_m": "tip deflection",
    "boom{i}_tip_w_m": "tip deflection",
}


def boom_columns(i: int) -> list[str]:
    """Column names of boom ``i`` (1-based)."""
    return [tpl.format(i=i) for tpl in BOOM_COLUMN_TEMPLATES]


def required_columns(n_booms: int) -> list[str]:
    """Every schema column of a trajectory of ``n_booms`` booms: :data:`BASE_COLUMNS` (H among them), then each
    boom's. Its order is that of the frames built from it (the example adapter's, an external file read through a
    column map); :func:`row_columns` is the same columns in the order of a model's output row."""
    cols = list(BASE_COLUMNS)
    for i in range(1, n_booms + 1):
        cols += boom_columns(i)
    return cols


_H_COLUMNS = ("H_x_Nms", "H_y_Nms", "H_z_Nms")


def row_columns(n_booms: int) -> list[str]:
    """The schema columns in the order of a model's output row: time, angles and body rates, each boom's length and
    tip deflections, then the angular momentum H last (the order the comparisons measure channels in,
    ``comparisons.core.align.compared_channels``). The same columns as :func:`required_columns`, which puts H before
    the booms."""
    cols = [c for c in BASE_COLUMNS if c not in _H_COLUMNS]
    for i in range(1, n_booms + 1):
        cols += boom_columns(i)
    return cols + list(_H_COLUMNS)


def _boom_template(column: str) -> str | None:
    """The boom column template ``column`` is an instance of (``boom3_tip_v_m`` -> ``boom{i}_tip_v_m``), if any."""
    for tpl in BOOM_COLUMN_TEMPLATES:
        head, tail = tpl.split("{i}")
        middle = column[len(head) : len(column) - len(tail)]
        if column.startswith(head) and column.endswith(tail) and middle.isdigit() and int(middle) >= 1:
            return tpl
    return None


def column_unit(column: str) -> str:
    """The schema unit of ``column`` ("" for a column the schema does not define)."""
    if column in BASE_COLUMNS:
        return BASE_COLUMNS[column][0]
    tpl = _boom_template(column)
    return BOOM_COLUMN_TEMPLATES[tpl][0] if tpl else ""


def column_kind(column: str) -> str:
    """The kind of quantity of a schema column (``angle``, ``rate``, ``tip deflection``, ``length``, ``angular
    momentum``, ``time``); "" for a column the schema does not define (a model's own extras)."""
    if column in COLUMN_KINDS:
        return COLUMN_KINDS[column]
    tpl = _boom_template(column)
    return BOOM_COLUMN_KINDS[tpl] if tpl else ""


class TrajectoryError(ValueError):
    """A trajectory does not follow the schema."""


def validate(df: pd.DataFrame, scenario: Scenario | None = None, extra_prefix: str = "") -> None:
    """Raise :class:`TrajectoryError` unless ``df`` follows the schema (and the scenario's grid). Columns beyond the
    schema's must start with ``extra_prefix`` (a model's extras; "" admits none)."""
    n_booms = len(scenario.booms) if scenario is not None else count_booms(df)
    missing = [c for c in required_columns(n_booms) if c not in df.columns]
    if missing:
        raise TrajectoryError(f"missing columns {missing}")
    known = set(required_columns(n_booms))
    stray = [c for c in df.columns if c not in known and not (extra_prefix and c.startswith(extra_prefix))]
    if stray:
        allowed = f"extras prefixed {extra_prefix!r}" if extra_prefix else "extras (none admitted here)"
        raise TrajectoryError(f"columns {stray} are neither schema columns nor {allowed}")
    for key in ("scenario", "model"):
        if key not in df.attrs:
            raise TrajectoryError(f"attrs[{key!r}] missing")
    if scenario is not None:
        t_expected = scenario.times_s()
        t = df["t_s"].to_numpy()
        if t.shape != t_expected.shape or not np.allclose(t, t_expected, rtol=0, atol=1e-9 * max(1.0, t_expected[-1])):
            raise TrajectoryError("t_s does not match the scenario's output grid")


def count_booms(df: pd.DataFrame) -> int:
    """Number of booms of a trajectory, from its boomN_length_m columns."""
    n = 0
    while f"boom{n + 1}_length_m" in df.columns:
        n += 1
    return n


def metadata(scenario: Scenario, model: str, settings: Mapping[str, Any], wall_time_s: float) -> dict[str, Any]:
    """The ``df.attrs`` of a model's trajectory of ``scenario`` (docs/trajectory.md)."""
    return {
        "scenario": scenario.name,
        "scenario_hash": scenario.content_hash,
        "problem_hash": scenario.problem_hash,
        "model": model,
        "model_settings": dict(settings),
        "package_version": package_version(),
        "wall_time_s": float(wall_time_s),
        "n_booms": len(scenario.booms),
        "origin": dict(scenario.origin),  # library name or file, and the overrides: which scenario this is a run of
    }


def write(df: pd.DataFrame, out_dir: Path) -> tuple[Path, Path]:
    """Write ``trajectory.parquet`` and ``meta.json`` atomically into ``out_dir``."""
    import io

    out_dir = Path(out_dir)
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    traj = out_dir / "trajectory.parquet"
    meta = out_dir / "meta.json"
    atomic_write_bytes(traj, buf.getvalue())
    atomic_write_bytes(meta, (json.dumps(df.attrs, indent=2, sort_keys=True, default=str) + "\n").encode())
    return traj, meta


def read(path: Path) -> pd.DataFrame:
    """Read a trajectory parquet file; ``attrs`` come from the parquet metadata or a ``meta.json`` beside it.
    Both are checked to be regular files of bounded size before they are opened (ValueError naming the file)."""
    import pandas as pd

    from scenarios.files import regular_file

    path = Path(path)
    regular_file(path, "trajectory file", MAX_FILE_BYTES)
    df = pd.read_parquet(path)
    meta = path.with_name("meta.json")
    if not df.attrs and meta.exists():
        regular_file(meta, "trajectory metadata file", MAX_META_BYTES)
        df.attrs.update(json.loads(meta.read_text()))
    return df
