"""Classic lumped-parameter seated-human models (vertical only): the baselines users pick today.

Parameter sets from ``shared/reference/lumped_models.csv``; the full 4-DOF sets there are
UNVERIFIED-RECALL (recalled from review tables, plausibility-checked only), so reports must
say so; they are baselines for comparison, never validation targets.

- Wan & Schimmels (1995): four masses (thighs + pelvis, viscera, upper torso, head), a chain
  seat-m1-m2-m3-m4 plus a spine path m1-m3.
- Boileau & Rakheja (1998): the chain seat-m1-m2-m3-m4.

Each model is linear; :func:`simulate_lumped` integrates it exactly (zero-order hold on the
seat acceleration) so its records go through the same analysis as the 3D model's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

STATUS = "UNVERIFIED-RECALL (shared/reference/lumped_models.csv): a baseline, not a target"


@dataclass(frozen=True)
class LumpedModel:
    """Masses (kg) and spring-dampers (node i, node j, k N/m, c N.s/m); node 0 is the seat."""

    name: str
    masses: tuple[float, ...]
    links: tuple[tuple[int, int, float, float], ...]
    head_index: int = 4

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of the masses and the seat coupling vectors (kb, cb) (absolute coordinates)."""
        n = len(self.masses)
        m = np.diag(self.masses)
        k = np.zeros((n + 1, n + 1))
        c = np.zeros((n + 1, n + 1))
        for i, j, kk, cc in self.links:
            for mat, v in ((k, kk), (c, cc)):
                mat[i, i] += v
                mat[j, j] += v
                mat[i, j] -= v
                mat[j, i] -= v
        return m, c[1:, 1:], k[1:, 1:], k[1:, 0], c[1:, 0]


WAN_SCHIMMELS_1995 = LumpedModel(
    "Wan & Schimmels 1995 (4-DOF)", (36.0, 5.5, 15.0, 4.17),
    ((0, 1, 49340.0, 2475.0), (1, 2, 20000.0, 330.0), (2, 3, 10000.0, 200.0),
     (3, 4, 134400.0, 250.0), (1, 3, 192000.0, 909.1)))

BOILEAU_RAKHEJA_1998 = LumpedModel(
    "Boileau & Rakheja 1998 (4-DOF)", (12.78, 8.62, 28.49, 5.31),
    ((0, 1, 90000.0, 2064.0), (1, 2, 162800.0, 4585.0), (2, 3, 183000.0, 4750.0),
     (3, 4, 310000.0, 400.0)))

BASELINES = (WAN_SCHIMMELS_1995, BOILEAU_RAKHEJA_1998)


def simulate_lumped(model: LumpedModel, seat_acc_z: np.ndarray, fs: float) -> dict[str, np.ndarray]:
    """Response to a vertical seat acceleration record (m/s2, sampled at ``fs`` Hz).

    Coordinates relative to the seat, exact zero-order-hold integration. Returns
    ``seat.a_z``, ``head.a_z`` (absolute acceleration of the head mass, m/s2) and
    ``seat.F_z`` (dynamic force on the seat, N, with the contract's sign: minus the body's
    weight is left out, the dynamic part is -sum m_i a_i).
    """
    m, c, k, _, _ = model.matrices()
    n = len(model.masses)
    minv = np.linalg.inv(m)
    ones = np.ones(n)
    # relative coordinates z = x - x0: M z'' + C z' + K z = -M 1 a0 (springs to the seat are
    # in K, C already, since relative displacement of node 0 is zero)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ k
    a[n:, n:] = -minv @ c
    b = np.zeros(2 * n)
    b[n:] = -ones
    dt = 1.0 / fs
    aug = np.zeros((2 * n + 1, 2 * n + 1))
    aug[:2 * n, :2 * n] = a * dt
    aug[:2 * n, 2 * n] = b * dt
    e = expm(aug)
    phi, gam = e[:2 * n, :2 * n], e[:2 * n, 2 * n]
    x = np.zeros(2 * n)
    acc_rel = np.empty((seat_acc_z.size, n))
    for i, a0 in enumerate(seat_acc_z):
        acc_rel[i] = a[n:] @ x + b[n:] * a0
        x = phi @ x + gam * a0
    acc_abs = acc_rel + seat_acc_z[:, None]
    force = -(acc_abs @ np.array(model.masses))
    return {"seat.a_z": np.asarray(seat_acc_z, float),
            "head.a_z": acc_abs[:, model.head_index - 1], "seat.F_z": force}
