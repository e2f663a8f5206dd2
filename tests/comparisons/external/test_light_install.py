"""The light install certifies an export: the core and the report extra, without Exudyn, Basilisk, the formats
extra or any test tool (docs/external/column-maps.md, "Install"). Checked by certifying a CSV export in a fresh
interpreter in which those packages cannot be imported, so that an import of one of them anywhere on the path of
``xval certify --trajectories`` fails this test."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np

import reference_model
import scenarios

NAME = "analytic_pitch_libration"  # in the analytic suite: rigid, two booms
SHORT = "output.duration_orbits=0.3"
#: what the light install does not have (top-level import names)
ABSENT = ("exudyn", "Basilisk", "h5py", "ccsds_ndm", "pytest", "_pytest", "hypothesis", "ruff", "importlinter")

MAP = """
model = "light_tool"
capabilities = ["rigid_booms"]
[time]
column = "time"
[columns]
roll_rad = "roll"
yaw_rad = "yaw"
pitch_rad = "pitch"
omega_x_radps = "wx"
omega_y_radps = "wy"
omega_z_radps = "wz"
"boom*_length_m" = { scenario = "length" }
"boom*_tip_v_m" = { value = 0.0 }
"boom*_tip_w_m" = { value = 0.0 }
H_x_Nms = "hx"
H_y_Nms = "hy"
H_z_Nms = "hz"
"""


def test_certify_an_export_without_the_heavy_extras(tmp_path):
    """A CSV export of the reference trajectory certifies (exit 0, CONFORMS ON WHAT WAS TESTED or CONFORMS) with the
    packages of ``ABSENT`` blocked at import; the blocker itself is checked to block."""
    import pandas as pd

    sc = scenarios.load(NAME, [SHORT])
    df = reference_model.simulate(sc)
    folder = tmp_path / "exports"
    folder.mkdir()
    export = pd.DataFrame({"time": df.t_s, "roll": df.roll_rad, "yaw": df.yaw_rad, "pitch": df.pitch_rad,
                           "wx": df.omega_x_radps, "wy": df.omega_y_radps, "wz": df.omega_z_radps,
                           "hx": df.H_x_Nms, "hy": df.H_y_Nms, "hz": df.H_z_Nms})  # fmt: skip
    export.to_csv(folder / f"{NAME}.csv", index=False)
    (tmp_path / "map.toml").write_text(MAP)
    out = tmp_path / "certify"
    script = textwrap.dedent(f"""
        import importlib.abc, sys
        ABSENT = {ABSENT!r}
        class Absent(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ABSENT:
                    raise ModuleNotFoundError(f"No module named {{name!r}} (light install)")
        sys.meta_path.insert(0, Absent())
        try:
            import exudyn  # noqa: F401
        except ModuleNotFoundError:
            pass
        else:
            raise SystemExit("the blocker does not block")
        from comparisons.cli import main
        sys.exit(main(["certify", "light_tool", "--trajectories", {str(folder)!r},
                       "--map", {str(tmp_path / "map.toml")!r}, "--suites", "analytic", "--set", {SHORT!r},
                       "--out", {str(out)!r}, "--quiet", "--no-resume"]))
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert proc.returncode in (0, 1), proc.stderr[-3000:]
    doc = json.loads((out / "conformance.json").read_text())
    verdicts = {r["name"]: r["verdict"] for r in doc["results"]}
    assert verdicts[NAME] == "pass", verdicts
    assert "light install" not in proc.stderr, proc.stderr[-3000:]
    assert np.isfinite(df.pitch_rad).all()
