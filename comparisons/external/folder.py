"""A folder of external trajectories (one file per scenario) and a column map as a model the suite can certify."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from comparisons.external.column_map import ColumnMap, ColumnMapError
from comparisons.external.read import read_external

if TYPE_CHECKING:
    import pandas as pd

    from scenarios.schema import Scenario


#: the suffixes of an export file, in the order they are looked for (``comparisons.external.formats``)
EXPORT_SUFFIXES = (".parquet", ".csv", ".txt", ".mat", ".npz", ".aem", ".xml", ".kvn")
_ANY = EXPORT_SUFFIXES[0] + "".join(f", {s}" for s in EXPORT_SUFFIXES[1:-1]) + f" or {EXPORT_SUFFIXES[-1]}"


def trajectory_file(folder: Path, scenario_name: str) -> Path | None:
    """``FOLDER/NAME.SUFFIX`` for the first of ``EXPORT_SUFFIXES`` that exists."""
    for suffix in EXPORT_SUFFIXES:
        path = Path(folder) / f"{scenario_name}{suffix}"
        if path.is_file():
            return path
    return None


@dataclass(frozen=True)
class ExternalModelSpec:
    """Builds the ModelSpec of a folder of external trajectories (one file per scenario) and a column map: the
    model's simulate reads the file; a scenario without a file is not applicable to it."""

    folder: Path
    cmap: ColumnMap

    def spec(self):
        from scenarios.model_interface import ModelSpec, RunHints

        folder, cmap = Path(self.folder), self.cmap

        def simulate(scenario: Scenario, options: Any = None, *, progress: bool = False) -> pd.DataFrame:
            path = trajectory_file(folder, scenario.name)
            if path is None:
                raise ColumnMapError(f"{folder}: no {scenario.name}{_ANY}")
            return read_external(path, cmap, scenario)

        class _FolderSpec(ModelSpec):
            """A folder is applicable to the scenarios it holds a file of: a per-scenario fact no capability set can
            state, so the folder's spec adds it to what the capabilities miss."""

            def missing(self, scenario: Scenario, options: Any = None) -> list[str]:
                out = super().missing(scenario, options)
                if trajectory_file(folder, scenario.name) is None:
                    out.append(f"trajectory: no {scenario.name}{_ANY} in {folder}")
                return out

        def fingerprint(scenario: Scenario | None) -> str | None:
            """What the 'model's' result of a scenario is: the bytes of its file and of the column map (a stored
            judgement of it is reused only while both are unchanged)."""
            import hashlib

            path = trajectory_file(folder, scenario.name) if scenario is not None else None
            files = [Path(cmap.path)] if cmap.path else []
            files += [path] if path is not None else []
            h = hashlib.sha256()
            for file in files:
                if not file.is_file():
                    return None
                h.update(f"{file.name}\0".encode())
                with file.open("rb") as fh:
                    for block in iter(lambda fh=fh: fh.read(1 << 20), b""):
                        h.update(block)
            return "files:" + h.hexdigest()

        return _FolderSpec(
            name=cmap.model,
            version="external",
            description=f"trajectories read from {folder} with the column map {cmap.path}",
            parse_options=dict,  # a folder of files takes no options
            simulate=simulate,
            capabilities=cmap.capabilities,
            # never cached (the files may change under the same names); its identity is the files' digest
            hints=RunHints(cacheable=False, fingerprint=fingerprint),
        )
