"""Trajectories written by tools the suite does not import (``docs/models.md``, "Trajectories from other tools").

A column map (``column_map``) says where each schema column is in their file; ``tables`` reads the mapped columns,
bounded; ``read`` turns them into a schema trajectory of a scenario; ``folder`` makes a folder of such files a model
``xval certify --trajectories`` can judge.
"""

from comparisons.external.column_map import ColumnMap, ColumnMapError, load_column_map, parse_column_map
from comparisons.external.folder import ExternalModelSpec, trajectory_file
from comparisons.external.read import read_external

__all__ = [
    "ColumnMap",
    "ColumnMapError",
    "ExternalModelSpec",
    "load_column_map",
    "parse_column_map",
    "read_external",
    "trajectory_file",
]
