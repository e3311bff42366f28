"""Linear 7-DOF full-car ride model with a seat mounting point (two-way coupling).

Degrees of freedom (``q``, small motions about static equilibrium, ISO axes x
forward, y left, z up, right-handed rotations):

==========  =====  =============================================================
``z``       m      body heave at the centre of gravity (CG), up positive
``phi``     rad    body roll about x (positive: left side up)
``theta``   rad    body pitch about y (positive: nose down, x·theta down)
``zu_fl`` … m      wheel (unsprung mass) heave: front-left, front-right,
                   rear-left, rear-right
==========  =====  =============================================================

Corners: front at ``x = +a``, rear at ``x = -b``, left at ``y = +track/2``. The
body's vertical displacement above corner ``i`` is ``z + y_i phi - x_i theta``.
Each corner has a linear suspension spring/damper (body-wheel) and a linear
tyre spring/damper (wheel-road; the tyre can pull, i.e. no lift-off). No
anti-roll bars.

Seat mounting point at ``r_s = (x_s, y_s, z_s)`` from the CG. Small-angle rigid
body kinematics (centripetal terms are second order and dropped)::

    a_x = z_s theta''          alpha_x = phi''
    a_y = -z_s phi''           alpha_y = theta''
    a_z = z'' + y_s phi'' - x_s theta''    alpha_z = 0

(kinematic accelerations, gravity excluded). The body has no surge, sway or yaw
DOF, so ``a_x``, ``a_y`` come from pitch and roll only and ``alpha_z = 0``.

Occupant load: the occupant's force ``F`` and moment ``M`` on the seat act at
``r_s``. The model is linearised about the equilibrium that already carries a
static seat load ``F_static_z`` (N, default ``-75 g``): only ``dF = F - (0, 0,
F_static_z)`` drives the body, as heave force ``dF_z``, roll moment
``M_x + y_s dF_z - z_s F_y`` and pitch moment ``M_y + z_s F_x - x_s dF_z``
(``F_x``, ``F_y``, ``M_z`` act on no other DOF). An occupant at rest
(``F = (0, 0, F_static_z)``, ``M = 0``) on a flat road therefore gives exactly
zero motion. Set ``F_static_z = 0`` for an empty seat.

Time integration is exact for the linear system: each internal step ``h`` uses
the matrix exponential of the augmented system (scipy.linalg.expm) with the
road heights first-order held (linear between internal-step samples, so the
road velocity in the tyre damper is their difference quotient) and the seat load
zero-order held (constant over the communication step, as FMI co-simulation
inputs are). A communication step ``dt`` advances whole internal steps plus one
shorter last step; discretisations for step lengths other than ``h`` are
computed on demand and cached per model instance.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import scipy.linalg

from seatmodel.errors import SimulationError
from seatmodel.interface import G_STANDARD
from seatmodel.vehicles.road import RoadParams, RoadProfile

DOF_NAMES: tuple[str, ...] = ("z", "phi", "theta", "zu_fl", "zu_fr", "zu_rl", "zu_rr")
CORNERS: tuple[str, ...] = ("fl", "fr", "rl", "rr")

#: Inputs of the steppable model (the occupant's load on the seat, N and N.m).
INPUT_NAMES: tuple[str, ...] = ("seat.F_x", "seat.F_y", "seat.F_z",
                                "seat.M_x", "seat.M_y", "seat.M_z")

#: Outputs of the steppable model, in order. Extend at the end only.
OUTPUT_NAMES: tuple[str, ...] = (
    "seat.a_x", "seat.a_y", "seat.a_z", "seat.alpha_x", "seat.alpha_y", "seat.alpha_z",
    "body.z", "body.phi", "body.theta", "body.a_z",
    "wheel.z_fl", "wheel.z_fr", "wheel.z_rl", "wheel.z_rr",
    "road.z_fl", "road.z_fr", "road.z_rl", "road.z_rr",
    "tyre.F_fl", "tyre.F_fr", "tyre.F_rl", "tyre.F_rr",
    "seat.d_z",
)


@dataclass(frozen=True)
class FullCarParams:
    """Mid-size passenger car, 7-DOF ride model (SI units in the names).

    Defaults are typical textbook values for a mid-size saloon (not one measured
    car): sprung mass 1300 kg, wheelbase 2.7 m with the CG 1.2 m behind the front
    axle, pitch/roll radii of gyration of about 1.24 m / 0.59 m, suspension rates
    giving body ride frequencies of about 1.2-1.4 Hz with ~30 % damping, tyre
    radial stiffness 200 kN/m and unsprung masses 45/40 kg per corner giving
    wheel hop near 11-12 Hz (the ranges usual in vehicle-dynamics textbooks,
    e.g. Gillespie, Fundamentals of Vehicle Dynamics, ch. 5). The occupant is
    not included in the sprung mass.
    """

    sprung_mass_kg: float = 1300.0
    roll_inertia_kg_m2: float = 450.0
    pitch_inertia_kg_m2: float = 2000.0
    unsprung_mass_front_kg: float = 45.0
    unsprung_mass_rear_kg: float = 40.0
    k_susp_front_n_per_m: float = 23000.0
    k_susp_rear_n_per_m: float = 24000.0
    c_susp_front_n_s_per_m: float = 1700.0
    c_susp_rear_n_s_per_m: float = 1600.0
    k_tyre_front_n_per_m: float = 200000.0
    k_tyre_rear_n_per_m: float = 200000.0
    c_tyre_front_n_s_per_m: float = 100.0
    c_tyre_rear_n_s_per_m: float = 100.0
    a_m: float = 1.2
    b_m: float = 1.5
    track_front_m: float = 1.55
    track_rear_m: float = 1.53

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not np.isfinite(v):
                raise ValueError(f"{f.name} must be finite, got {v!r}")
            positive = f.name.startswith(("sprung", "roll", "pitch", "unsprung", "k_",
                                          "a_m", "b_m", "track"))
            if positive and v <= 0:
                raise ValueError(f"{f.name} must be > 0, got {v!r}")
            if not positive and v < 0:
                raise ValueError(f"{f.name} must be >= 0, got {v!r}")

    @property
    def wheelbase_m(self) -> float:
        """Distance between the axles (m)."""
        return self.a_m + self.b_m

    def corner_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """Corner positions relative to the CG (m): x_i, y_i for fl, fr, rl, rr."""
        x = np.array([self.a_m, self.a_m, -self.b_m, -self.b_m])
        y = np.array([self.track_front_m, -self.track_front_m,
                      self.track_rear_m, -self.track_rear_m]) / 2.0
        return x, y


@dataclass(frozen=True)
class SeatMount:
    """Seat mounting point relative to the body CG (m) and static seat load (N).

    Defaults: driver's seat of a left-hand-drive car, 0.1 m behind the CG,
    0.37 m left of the centre line, 0.2 m below the CG (an assumed typical
    layout); static load of a 75 kg occupant, ``-75 g``.
    """

    x_m: float = -0.1
    y_m: float = 0.37
    z_m: float = -0.2
    static_force_z_n: float = -75.0 * G_STANDARD

    def __post_init__(self) -> None:
        for f in fields(self):
            if not np.isfinite(getattr(self, f.name)):
                raise ValueError(f"{f.name} must be finite")


def second_order_matrices(car: FullCarParams, seat: SeatMount
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping, stiffness and input matrices of ``M q'' + C q' + K q = E u``.

    ``u = [r_fl, r_fr, r_rl, r_rr, rdot_fl .. rdot_rr, dF_x, dF_y, dF_z, M_x, M_y, M_z]``
    (m, m/s, N, N.m), ``dF = F - (0, 0, F_static_z)``.

    Returns
    -------
    M, C, K : ndarray, shape (7, 7)
    E : ndarray, shape (7, 14)
    """
    xc, yc = car.corner_xy()
    t = np.column_stack([np.ones(4), yc, -xc])  # body vertical at corners = t @ [z, phi, theta]
    ks = np.array([car.k_susp_front_n_per_m] * 2 + [car.k_susp_rear_n_per_m] * 2)
    cs = np.array([car.c_susp_front_n_s_per_m] * 2 + [car.c_susp_rear_n_s_per_m] * 2)
    kt = np.array([car.k_tyre_front_n_per_m] * 2 + [car.k_tyre_rear_n_per_m] * 2)
    ct = np.array([car.c_tyre_front_n_s_per_m] * 2 + [car.c_tyre_rear_n_s_per_m] * 2)
    mu = np.array([car.unsprung_mass_front_kg] * 2 + [car.unsprung_mass_rear_kg] * 2)

    def assemble(s: np.ndarray, tyre: np.ndarray) -> np.ndarray:
        out = np.zeros((7, 7))
        out[:3, :3] = t.T @ np.diag(s) @ t
        out[:3, 3:] = -t.T @ np.diag(s)
        out[3:, :3] = -np.diag(s) @ t
        out[3:, 3:] = np.diag(s + tyre)
        return out

    m = np.diag([car.sprung_mass_kg, car.roll_inertia_kg_m2, car.pitch_inertia_kg_m2, *mu])
    c = assemble(cs, ct)
    k = assemble(ks, kt)
    e = np.zeros((7, 14))
    e[3:, 0:4] = np.diag(kt)
    e[3:, 4:8] = np.diag(ct)
    xs, ys, zs = seat.x_m, seat.y_m, seat.z_m
    # generalised forces of the seat load on (z, phi, theta)
    e[0, 10] = 1.0
    e[1, 8 + 1] = -zs      # F_y
    e[1, 10] = ys          # dF_z
    e[1, 11] = 1.0         # M_x
    e[2, 8 + 0] = zs       # F_x
    e[2, 10] = -xs         # dF_z
    e[2, 12] = 1.0         # M_y
    return m, c, k, e


def state_space(car: FullCarParams, seat: SeatMount) -> tuple[np.ndarray, np.ndarray]:
    """First-order system ``x' = A x + B u``, ``x = [q, q']`` (14 states), u as above."""
    m, c, k, e = second_order_matrices(car, seat)
    minv = np.diag(1.0 / np.diag(m))
    a = np.zeros((14, 14))
    a[:7, 7:] = np.eye(7)
    a[7:, :7] = -minv @ k
    a[7:, 7:] = -minv @ c
    b = np.zeros((14, 14))
    b[7:, :] = minv @ e
    return a, b


def seat_kinematics(seat: SeatMount) -> np.ndarray:
    """Matrix S (6, 3): seat [a_x, a_y, a_z, alpha_x, alpha_y, alpha_z] = S @ [z'', phi'', theta'']."""
    xs, ys, zs = seat.x_m, seat.y_m, seat.z_m
    return np.array([
        [0.0, 0.0, zs],
        [0.0, -zs, 0.0],
        [1.0, ys, -xs],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0],
    ])


def natural_frequencies(car: FullCarParams) -> dict[str, float]:
    """Undamped natural frequencies (Hz) of the 7 modes, labelled by dominant DOF.

    Each mode is labelled with the DOF of largest modal kinetic energy: ``heave``,
    ``roll``, ``pitch`` or ``wheel_fl`` .. ``wheel_rr``.
    """
    m, _, k, _ = second_order_matrices(car, SeatMount())
    w2, vec = scipy.linalg.eigh(k, m)
    labels = ("heave", "roll", "pitch", "wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
    out: dict[str, float] = {}
    for i in range(7):
        energy = np.diag(m) * vec[:, i] ** 2
        name = labels[int(np.argmax(energy))]
        while name in out:  # two modes dominated by one DOF: keep both
            name += "'"
        out[name] = float(np.sqrt(w2[i]) / (2.0 * np.pi))
    return out


def static_tyre_loads(car: FullCarParams, seat: SeatMount,
                      g: float = G_STANDARD) -> np.ndarray:
    """Static tyre loads (N, compression positive) fl, fr, rl, rr, including the seat load.

    Solves ``K q = f`` for the gravity loads of all masses plus the static seat load
    (the split over four corners is statically indeterminate and follows the
    stiffnesses); the tyre load is ``-k_t (zu - 0)`` at each corner.
    """
    m, _, k, e = second_order_matrices(car, seat)
    f = -g * np.array([car.sprung_mass_kg, 0.0, 0.0, *np.diag(m)[3:]])
    u = np.zeros(14)
    u[10] = seat.static_force_z_n
    f = f + e @ u
    q = np.linalg.solve(k, f)
    kt = np.diag(k)[3:] - np.array([car.k_susp_front_n_per_m] * 2 + [car.k_susp_rear_n_per_m] * 2)
    return -kt * q[3:]


@dataclass(frozen=True)
class _Discretisation:
    phi: np.ndarray     # (14, 14)
    g_r0: np.ndarray    # (14, 4) road at step start
    g_r1: np.ndarray    # (14, 4) road at step end
    g_f: np.ndarray     # (14, 6) held seat load


def discretise(a: np.ndarray, b: np.ndarray, h: float) -> _Discretisation:
    """Exact discretisation over ``h`` s: road first-order hold, seat load zero-order hold.

    With ``u(tau) = u0 + du tau`` the augmented matrix ``[[A, B, 0], [0, 0, I], [0, 0, 0]]``
    gives ``x(h) = Phi x0 + G1 u0 + G2 du``. The road rate input equals ``du`` of the
    road heights, so it is folded into the road terms.
    """
    n, m = a.shape[0], b.shape[1]
    aug = np.zeros((n + 2 * m, n + 2 * m))
    aug[:n, :n] = a
    aug[:n, n:n + m] = b
    aug[n:n + m, n + m:] = np.eye(m)
    ex = scipy.linalg.expm(aug * h)
    phi = ex[:n, :n]
    g1 = ex[:n, n:n + m]
    g2 = ex[:n, n + m:]
    rate = (g1[:, 4:8] + g2[:, 0:4]) / h   # coefficient of (r1 - r0)
    return _Discretisation(phi=phi, g_r0=g1[:, 0:4] - rate, g_r1=rate, g_f=g1[:, 8:14])


class FullCarModel:
    """Steppable 7-DOF ride model (the Python reference of the native VehicleRide).

    Parameters
    ----------
    car : FullCarParams
    seat : SeatMount
    road : RoadParams or None
        ``None`` gives a flat road.
    speed_m_s : float
        Forward speed (m/s), >= 0.
    dt_s : float
        Internal step (s) at which the road is sampled.

    Notes
    -----
    Inputs (``input_names``): the occupant's force (N) and moment (N.m) on the seat,
    seat axes. Outputs (``output_names``): see :data:`OUTPUT_NAMES`; ``tyre.F_*``
    are total tyre loads (static + dynamic, N, compression positive), ``road.z_*``
    the road heights under the wheels (m), ``body.*`` the CG heave (m), roll and
    pitch (rad) and CG vertical acceleration (m/s2), ``seat.d_z`` the seat point's
    vertical displacement (m).
    """

    input_names: tuple[str, ...] = INPUT_NAMES
    output_names: tuple[str, ...] = OUTPUT_NAMES

    def __init__(self, car: FullCarParams | None = None, seat: SeatMount | None = None,
                 road: RoadParams | None = None, speed_m_s: float = 20.0,
                 dt_s: float = 0.001) -> None:
        self.car = car if car is not None else FullCarParams()
        self.seat = seat if seat is not None else SeatMount()
        if not (np.isfinite(speed_m_s) and speed_m_s >= 0):
            raise ValueError(f"speed_m_s must be finite and >= 0, got {speed_m_s!r}")
        if not (np.isfinite(dt_s) and 0 < dt_s <= 0.01):
            raise ValueError(f"dt_s must be in (0, 0.01] s, got {dt_s!r}")
        self.speed_m_s = float(speed_m_s)
        self.dt_s = float(dt_s)
        self.road = RoadProfile(road) if road is not None else None
        self._a, self._b = state_space(self.car, self.seat)
        self._std = discretise(self._a, self._b, self.dt_s)
        self._cache: dict[float, _Discretisation] = {}
        self._skin = seat_kinematics(self.seat)
        self._kt = np.array([self.car.k_tyre_front_n_per_m] * 2 + [self.car.k_tyre_rear_n_per_m] * 2)
        self._ct = np.array([self.car.c_tyre_front_n_s_per_m] * 2
                            + [self.car.c_tyre_rear_n_s_per_m] * 2)
        self._tyre_static = static_tyre_loads(self.car, self.seat)
        self._f_static = np.array([0.0, 0.0, self.seat.static_force_z_n, 0.0, 0.0, 0.0])
        self.reset()

    # -- protocol ---------------------------------------------------------------------
    def reset(self) -> None:
        """Back to t = 0, static equilibrium, resting occupant load."""
        self.time = 0.0
        self._x = np.zeros(14)
        self._f = self._f_static.copy()
        self._r = self._road_at(0.0)
        self._rdot = np.zeros(4)

    def advance(self, inputs: np.ndarray, dt_s: float) -> None:
        """Hold the seat load ``inputs`` (6,) and advance exactly ``dt_s`` seconds."""
        f = np.asarray(inputs, dtype=float).reshape(-1)
        if f.shape != (6,):
            raise ValueError(f"expected 6 inputs {INPUT_NAMES}, got shape {f.shape}")
        if not np.all(np.isfinite(f)):
            bad = [n for n, v in zip(INPUT_NAMES, f) if not np.isfinite(v)]
            raise ValueError(f"non-finite input(s): {', '.join(bad)}")
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be finite and > 0, got {dt_s!r}")
        self._f = f.copy()
        df = f - self._f_static
        h = self.dt_s
        n_full = int(np.floor(dt_s / h + 1e-9))
        rest = dt_s - n_full * h
        if rest < 1e-9 * h and n_full > 0:
            rest = 0.0
        steps = [h] * n_full + ([rest] if rest > 0 else [])
        t0 = self.time
        times = t0 + np.cumsum(steps)
        times[-1] = t0 + dt_s
        roads = self._road_at(times)
        x, r0 = self._x, self._r
        for i, hi in enumerate(steps):
            d = self._std if hi == h else self._disc(hi)
            r1 = roads[i]
            x = d.phi @ x + d.g_r0 @ r0 + d.g_r1 @ r1 + d.g_f @ df
            self._rdot = (r1 - r0) / hi
            r0 = r1
        if not np.all(np.isfinite(x)):
            raise SimulationError(f"vehicle state became non-finite at t = {times[-1]:.6g} s")
        self._x, self._r = x, r0
        self.time = float(times[-1])

    def outputs(self) -> np.ndarray:
        """Current outputs, ordered as :data:`OUTPUT_NAMES`."""
        u = np.concatenate([self._r, self._rdot, self._f - self._f_static])
        xdot = self._a @ self._x + self._b @ u
        qdd = xdot[7:]
        q = self._x[:7]
        qd = self._x[7:]
        seat_acc = self._skin @ qdd[:3]
        tyre = self._tyre_static - (self._kt * (q[3:] - self._r) + self._ct * (qd[3:] - self._rdot))
        seat_dz = q[0] + self.seat.y_m * q[1] - self.seat.x_m * q[2]
        return np.concatenate([seat_acc, q[:3], qdd[:1], q[3:], self._r, tyre, [seat_dz]])

    def get_state(self) -> bytes:
        """Serialise time, state, held inputs and road memory (float64 bytes)."""
        return np.concatenate([[self.time], self._x, self._f, self._r, self._rdot]).tobytes()

    def set_state(self, state: bytes) -> None:
        """Restore a state from :meth:`get_state`."""
        v = np.frombuffer(state, dtype=float)
        if v.shape != (1 + 14 + 6 + 4 + 4,):
            raise ValueError(f"state has {v.size} values, expected 29")
        self.time = float(v[0])
        self._x = v[1:15].copy()
        self._f = v[15:21].copy()
        self._r = v[21:25].copy()
        self._rdot = v[25:29].copy()

    # -- helpers ------------------------------------------------------------------------
    def _road_at(self, t: np.ndarray | float) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if self.road is None:
            return np.zeros(t.shape + (4,))
        return self.road.wheel_heights(t, self.speed_m_s, self.car.wheelbase_m)

    def _disc(self, h: float) -> _Discretisation:
        key = round(h, 12)
        d = self._cache.get(key)
        if d is None:
            if len(self._cache) >= 32:
                self._cache.clear()
            d = discretise(self._a, self._b, h)
            self._cache[key] = d
        return d
