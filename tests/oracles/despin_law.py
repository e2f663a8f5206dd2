"""Oracle: the de-spin law of a hub with rigid radial booms, I_z(t) omega_z(t) = H_0 (angular momentum about the spin
axis conserved, gravity off), with I_z(t) the hub's plus each boom's rod inertia rho L(t)^3 / 3 about its root at the
hub CM. Written from the closed form alone; it shares nothing with the models."""

from __future__ import annotations

import numpy as np


def spin_law_deviation(df, sc) -> float:
    """max |I_z(t) w_z(t) / H_0 - 1| with I_z(t) of rigid rods of the deployed lengths (booms radial from O_0)."""
    Iz = np.full(len(df), sc.hub.inertia[2, 2])
    for i, b in enumerate(sc.booms, start=1):
        Iz += b.density_kgpm * df[f"boom{i}_length_m"].to_numpy() ** 3 / 3
    H_z = Iz * df.omega_z_radps.to_numpy()
    return float(np.abs(H_z / H_z[0] - 1).max())
