"""The settled occupant as a discrete-time linear state space (small-signal model).

About its settled equilibrium the occupant is a linear system at small amplitude (MB_shear
and FE: a fixed set of compression contacts; MB_friction: sticking friction). MuJoCo
differentiates one physics step (``mujoco.mjd_transitionFD``); this module turns that into
a state space whose output sequence is the one :func:`seatmodel.simulate` gives for a small
input, sample for sample (definitions in ``docs/linear_model.md``):

State. ``xi_k = [dx_k; w_k]``. ``dx_k`` (``2 nv + na``) is MuJoCo's tangent-space deviation
of the state at communication point k from the settled state ``x_eq`` of t = 0: position
deviation (``mj_differentiatePos``, quaternions as rotation vectors), velocity deviation,
actuator-state deviation. ``w_k`` holds the acceleration-stage outputs (segment
accelerations, seat and contact forces) of the physics step that ended at point k: the
outputs the contract reads "from the last physics step".

Timing. With ``u_k`` the input held from t_k to t_{k+1}::

    dx_{k+1} = A_s dx_k + B_s u_k            (one physics step, mjd_transitionFD)
    w_{k+1}  = G_acc (C_s dx_k + D_s u_k)    (sensors of that step, output map linearised)
    dy_k     = G_pv C_s dx_k + P w_k         (position/velocity outputs at x_k, the rest)

so ``D = 0`` (no output at t_k depends on u_k), ``xi_0 = 0``, and
``y_k = y_eq + dy_k`` to first order. The communication step is ``solver.dt``.

Rigid-body modes. The seat base is a free body of 1e8 kg driven by its accelerations: its
position and orientation, with the occupant's free joint moving along, give eigenvalues at
1 (double integrators), and a few integrator states of the postural controllers are slower
than :data:`SLOW_MODE_HZ` (|z - 1| < 2e-5 at 1 ms). :meth:`LinearModel.frequency_response`
evaluates the full model (exact for any f > 0); :meth:`LinearModel.reduced` keeps these
modes unreduced (the "kept" block, only made minimal) and balances the stable remainder.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Mapping, Sequence

import mujoco
import numpy as np
import scipy.linalg as sla

from .interface import INPUT_NAMES, OUTPUT_NAMES

__all__ = ["LinearModel", "OutputJacobians", "StepJacobians", "Agreement", "BalancedTruncation",
           "linearize", "linearize_simulator", "linearize_mujoco", "step_jacobians",
           "sensor_outputs", "output_map_jacobians", "sampled_state_space", "balanced_truncation",
           "h1_agreement", "transmissibility_set", "load_linear_model", "SLOW_MODE_HZ"]

FD_EPS = 1e-6
"""Finite-difference step of ``mjd_transitionFD`` (state and control units), centred."""
SLOW_MODE_HZ = 0.01
"""Modes slower than this (|ln z| / dt < 2 pi SLOW_MODE_HZ), or not inside the unit circle,
are the "kept" block of :meth:`LinearModel.reduced`: the base's rigid-body modes and the
slowest controller integrators (time constants beyond 16 s)."""
_OUTPUT_FD_REL = 1e-6
"""Relative step of the central differences of the output map (per sensor value)."""


@dataclass(frozen=True, eq=False)
class StepJacobians:
    """``mjd_transitionFD`` of one physics step about a state, for chosen input actuators.

    ``dx' = A dx + B du`` (tangent-space state deviation, ``2 nv + na``); sensors of the
    step ``ds = C dx + D du`` (``nsensordata``: position/velocity-stage sensors at the
    step's start state, acceleration-stage ones computed during the step). ``dt`` (s).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    state_names: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class OutputJacobians:
    """A linearised output map from sensor rows to named outputs.

    ``dy_k = posvel @ ds(x_k) + acc @ ds(step x_{k-1} -> x_k)``: ``posvel`` (n_out,
    nsensordata) acts on the sensors at communication point k, ``acc`` on the sensors of
    the last physics step (the timing of :class:`seatmodel.simulator.Simulator`). ``y_eq``
    are the outputs at the operating point.
    """

    names: tuple[str, ...]
    posvel: np.ndarray
    acc: np.ndarray
    y_eq: np.ndarray


def _dof_names(model: mujoco.MjModel) -> list[str]:
    names = []
    width = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}
    for j in range(model.njnt):
        n = width.get(int(model.jnt_type[j]), 1)
        jn = model.joint(j).name or f"joint{j}"
        names += [jn] if n == 1 else [f"{jn}[{k}]" for k in range(n)]
    return names


def _act_names(model: mujoco.MjModel) -> list[str]:
    names = [""] * model.na
    for i in range(model.nu):
        adr, num = int(model.actuator_actadr[i]), int(model.actuator_actnum[i])
        for k in range(num if adr >= 0 else 0):
            an = model.actuator(i).name or f"actuator{i}"
            names[adr + k] = an if num == 1 else f"{an}[{k}]"
    return names


def step_jacobians(model: mujoco.MjModel, data: mujoco.MjData, actuators: Sequence[int],
                   eps: float = FD_EPS) -> StepJacobians:
    """Centred finite differences of one ``mj_step`` from ``data``'s state and controls.

    ``actuators``: the actuator ids whose controls are the inputs (columns of B and D).
    ``data`` is left unchanged.
    """
    nx = 2 * model.nv + model.na
    A = np.zeros((nx, nx))
    B = np.zeros((nx, model.nu))
    C = np.zeros((model.nsensordata, nx))
    D = np.zeros((model.nsensordata, model.nu))
    # Every perturbed step solves its constraints from a cold start. Warm-started from the
    # operating point's qacc, Newton accepts that guess after zero iterations whenever it
    # passes the tolerance test, so the step is discontinuous where the test flips: with
    # MuJoCo 4.1's settled FE state two thirds of the columns kept the unperturbed
    # constraint forces and A had |z| up to 4.2. Cold, each step converges (one Newton
    # iteration here) and the model is the 4.0.1 one to 2e-6 (docs/linear_model.md).
    flags = model.opt.disableflags
    model.opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_WARMSTART)
    try:
        mujoco.mjd_transitionFD(model, data, eps, True, A, B, C, D)
    finally:
        model.opt.disableflags = flags
    cols = np.asarray(actuators, dtype=int)
    dofs = _dof_names(model)
    names = ([f"dq:{n}" for n in dofs] + [f"v:{n}" for n in dofs]
             + [f"act:{n}" for n in _act_names(model)])
    return StepJacobians(A, B[:, cols], C, D[:, cols], float(model.opt.timestep), tuple(names))


def sensor_outputs(model: mujoco.MjModel, data: mujoco.MjData) -> OutputJacobians:
    """Every sensor value as an output (``name`` or ``name[k]``), with the Simulator's
    timing: acceleration-stage sensors from the last physics step, the others at the
    communication point."""
    n = model.nsensordata
    names, pv, acc = [], np.zeros((n, n)), np.zeros((n, n))
    for i in range(model.nsensor):
        adr, dim = int(model.sensor_adr[i]), int(model.sensor_dim[i])
        sn = model.sensor(i).name or f"sensor{i}"
        names += [sn] if dim == 1 else [f"{sn}[{k}]" for k in range(dim)]
        target = acc if model.sensor_needstage[i] == mujoco.mjtStage.mjSTAGE_ACC else pv
        target[adr:adr + dim, adr:adr + dim] = np.eye(dim)
    return OutputJacobians(tuple(names), pv, acc, data.sensordata.copy())


def output_map_jacobians(outmap, sensors_eq: np.ndarray,
                         names: Sequence[str] = OUTPUT_NAMES) -> OutputJacobians:
    """Central finite differences of ``outmap.outputs(posvel, acc)`` (the Simulator's
    :class:`~seatmodel.simulator.CoreOutputs`: the C core's output program on sensor rows)
    about ``posvel = acc = sensors_eq``.

    The map is linear in most entries and bilinear in the force/rotation ones, where a
    central difference is exact; the rotation vectors of quaternions are smooth at the
    identity (truncation error ~ step^2 = 1e-12).
    """
    s0 = np.asarray(sensors_eq, dtype=float)
    n = s0.size
    steps = _OUTPUT_FD_REL * np.maximum(1.0, np.abs(s0))
    plus = s0 + np.diag(steps)
    minus = s0 - np.diag(steps)
    base = np.broadcast_to(s0, (n, n))
    pv = (outmap.outputs(plus, base) - outmap.outputs(minus, base)) / (2.0 * steps[:, None])
    acc = (outmap.outputs(base, plus) - outmap.outputs(base, minus)) / (2.0 * steps[:, None])
    y_eq = outmap.outputs(s0[None], s0[None])[0]
    return OutputJacobians(tuple(names), pv.T.copy(), acc.T.copy(), y_eq)


@dataclass(frozen=True, eq=False)
class LinearModel:
    """Discrete-time state space ``xi_{k+1} = A xi_k + B u_k``, ``dy_k = C xi_k + D u_k``.

    ``u`` are the inputs :attr:`inputs` (for the occupant the six seat accelerations in
    m/s2 and rad/s2), ``dy`` the deviation of the outputs :attr:`outputs` from ``y_eq``
    (their values at the operating point, contract units), ``dt`` the sample time (s).
    Timing and state as in the module docstring: ``dy_k`` is the output at communication
    point k of a run whose input sample k is held from t_k to t_{k+1}.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    y_eq: np.ndarray
    state_names: tuple[str, ...] = ()

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    def frequency_response(self, f) -> np.ndarray:
        """``H(z) = C (zI - A)^-1 B + D`` at ``z = exp(2 pi j f dt)``: complex array
        (len(f), n_out, n_in), output units per input unit (e.g. (m/s2)/(m/s2), N/(m/s2)).

        ``f`` in Hz (finite, > 0: z = 1 is a pole of the base's rigid-body modes). One
        complex Schur form, then a back substitution for all frequencies at once.
        """
        fa = np.atleast_1d(np.asarray(f, dtype=float))
        if fa.ndim != 1 or not np.all(np.isfinite(fa)) or np.any(fa <= 0):
            raise ValueError("f must be a 1-D array of finite frequencies > 0 (Hz)")
        z = np.exp(2j * np.pi * fa * self.dt)
        t, u = sla.schur(self.A.astype(complex), output="complex")
        g = u.conj().T @ self.B
        n, m = self.n_states, self.B.shape[1]
        x = np.empty((n, fa.size, m), dtype=complex)
        for i in range(n - 1, -1, -1):
            known = t[i, i + 1:] @ x[i + 1:].reshape(n - i - 1, fa.size * m)
            x[i] = (g[i] + known.reshape(fa.size, m)) / (z - t[i, i])[:, None]
        h = (self.C @ u) @ x.reshape(n, -1)
        return np.moveaxis(h.reshape(-1, fa.size, m), 1, 0) + self.D

    def transmissibility(self, f, output: str, input: str) -> np.ndarray:
        """One entry of :meth:`frequency_response`: complex (len(f),), ``output`` per unit
        ``input`` (``seat.F_*``: force in N per m/s2; the apparent mass is minus that)."""
        i, j = self._out_index(output), self._in_index(input)
        sub = replace(self, B=self.B[:, [j]], C=self.C[[i]], D=self.D[[i]][:, [j]])
        return sub.frequency_response(f)[:, 0, 0]

    def _out_index(self, name: str) -> int:
        try:
            return self.outputs.index(name)
        except ValueError:
            raise ValueError(f"unknown output {name!r}; e.g. {', '.join(self.outputs[:4])} "
                             "...") from None

    def _in_index(self, name: str) -> int:
        try:
            return self.inputs.index(name)
        except ValueError:
            raise ValueError(f"unknown input {name!r}; known: {', '.join(self.inputs)}") from None

    def to_scipy(self):
        """As ``scipy.signal.StateSpace`` (discrete, ``dt``)."""
        from scipy import signal

        return signal.StateSpace(self.A, self.B, self.C, self.D, dt=self.dt)

    def simulate(self, u: np.ndarray) -> np.ndarray:
        """Output deviations ``dy`` (N, n_out) for inputs ``u`` (N, n_in) from ``xi_0 = 0``."""
        u = np.asarray(u, dtype=float)
        xi = np.zeros(self.n_states)
        out = np.empty((u.shape[0], self.C.shape[0]))
        for k in range(u.shape[0]):
            out[k] = self.C @ xi + self.D @ u[k]
            xi = self.A @ xi + self.B @ u[k]
        return out

    def kept_eigenvalues(self, slow_hz: float = SLOW_MODE_HZ) -> np.ndarray:
        """Eigenvalues of A that :meth:`reduced` keeps unreduced: not strictly inside the
        unit circle, or slower than ``slow_hz`` (the base's rigid-body modes at z = 1)."""
        z = np.linalg.eigvals(self.A)
        return z[~_is_stable(z, self.dt, slow_hz)]

    def select(self, outputs: Sequence[str] | None = None,
               inputs: Sequence[str] | None = None) -> "LinearModel":
        """The sub-system from ``inputs`` to ``outputs`` (names; None: all), same states."""
        oi = [self._out_index(n) for n in (outputs or self.outputs)]
        ii = [self._in_index(n) for n in (inputs or self.inputs)]
        return replace(self, B=self.B[:, ii], C=self.C[oi], D=self.D[oi][:, ii],
                       inputs=tuple(self.inputs[i] for i in ii),
                       outputs=tuple(self.outputs[i] for i in oi), y_eq=self.y_eq[oi])

    def reduced(self, order: int, slow_hz: float = SLOW_MODE_HZ) -> "LinearModel":
        """Balanced truncation of the stable part to ``order`` states; the kept block exact.

        The state is split (ordered real Schur form, then a Sylvester equation) into the
        stable part (|z| < 1 and faster than ``slow_hz``) and the kept block (the base's
        rigid-body modes at z = 1, anything not strictly stable, controller integrators
        slower than ``slow_hz``). The kept block is only made minimal (directions no input
        reaches or no output sees are dropped, e.g. the base's translation), never
        truncated. The stable part is balanced with every output scaled to unit H2 norm
        (forces in N would otherwise outweigh accelerations) and truncated to ``order``
        states. The result has ``order + n_kept`` states; reduce a :meth:`select`-ed
        sub-system for a better fit of fewer outputs.
        """
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
            raise ValueError(f"order must be a non-negative integer, got {order!r}")
        split = _split_kept(self.A, self.B, self.C, self.dt, slow_hz)
        a1, b1, c1 = split.stable
        if order > a1.shape[0]:
            raise ValueError(f"order {order} exceeds the {a1.shape[0]} stable states")
        bt = balanced_truncation(a1, b1, c1, int(order))
        a2, b2, c2 = _minimal(*split.kept, np.linalg.norm(self.B, axis=0),
                              np.linalg.norm(self.C, axis=1))
        A = sla.block_diag(bt.A, a2)
        B = np.vstack([bt.B, b2])
        C = np.hstack([bt.C, c2])
        names = tuple(f"balanced[{i}]" for i in range(order)) + tuple(
            f"kept[{i}]" for i in range(a2.shape[0]))
        return replace(self, A=A, B=B, C=C, state_names=names)

    def save(self, path: str | Path) -> Path:
        """Write A, B, C, D, dt, inputs, outputs, y_eq to ``.npz`` or ``.mat``
        (``scipy.io.savemat``; names as cell arrays of strings)."""
        p = Path(path)
        fields = dict(A=self.A, B=self.B, C=self.C, D=self.D, dt=np.float64(self.dt),
                      y_eq=self.y_eq)
        if p.suffix == ".npz":
            np.savez(p, inputs=np.array(self.inputs), outputs=np.array(self.outputs),
                     state_names=np.array(self.state_names), **fields)
        elif p.suffix == ".mat":
            from scipy.io import savemat

            cell = lambda names: np.array(list(names), dtype=object)  # noqa: E731
            savemat(p, dict(inputs=cell(self.inputs), outputs=cell(self.outputs),
                            state_names=cell(self.state_names), **fields))
        else:
            raise ValueError(f"unknown format {p.suffix!r}; use .npz or .mat")
        return p


def load_linear_model(path: str | Path) -> LinearModel:
    """Read a model written by :meth:`LinearModel.save` (``.npz`` or ``.mat``)."""
    p = Path(path)
    if p.suffix == ".npz":
        z = np.load(p)
        names = lambda key: tuple(str(s) for s in z[key])  # noqa: E731
        return LinearModel(z["A"], z["B"], z["C"], z["D"], float(z["dt"]), names("inputs"),
                           names("outputs"), z["y_eq"], names("state_names"))
    if p.suffix == ".mat":
        from scipy.io import loadmat

        z = loadmat(p)

        def names(key: str) -> tuple[str, ...]:
            return tuple(str(np.asarray(s).reshape(-1)[0]) for s in z[key].reshape(-1))

        return LinearModel(z["A"], z["B"], z["C"], z["D"], float(z["dt"].squeeze()),
                           names("inputs"), names("outputs"), z["y_eq"].reshape(-1),
                           names("state_names") if z["state_names"].size else ())
    raise ValueError(f"unknown format {p.suffix!r}; use .npz or .mat")


def sampled_state_space(step: StepJacobians, out: OutputJacobians,
                        input_names: Sequence[str]) -> LinearModel:
    """The state space with the output timing of the module docstring.

    ``w`` holds only the outputs that read the last step's sensors (nonzero rows of
    ``out.acc``).
    """
    acc_rows = np.flatnonzero(np.any(out.acc != 0.0, axis=1))
    g_acc = out.acc[acc_rows]
    nx, nw = step.A.shape[0], acc_rows.size
    A = np.zeros((nx + nw, nx + nw))
    A[:nx, :nx] = step.A
    A[nx:, :nx] = g_acc @ step.C
    B = np.vstack([step.B, g_acc @ step.D])
    C = np.zeros((len(out.names), nx + nw))
    C[:, :nx] = out.posvel @ step.C
    C[acc_rows, nx + np.arange(nw)] = 1.0
    D = out.posvel @ step.D  # zero: position/velocity sensors do not depend on controls
    names = step.state_names + tuple(f"w:{out.names[i]}" for i in acc_rows)
    return LinearModel(A, B, C, D, step.dt, tuple(input_names), tuple(out.names), out.y_eq,
                       names)


def linearize_mujoco(model: mujoco.MjModel, data: mujoco.MjData, actuators: Sequence[int],
                     outputs: OutputJacobians | None = None, *,
                     input_names: Sequence[str] | None = None,
                     eps: float = FD_EPS) -> LinearModel:
    """Linearise any MuJoCo model about ``data``'s state and controls.

    Inputs: the controls of ``actuators`` (ids); outputs: ``outputs`` (default
    :func:`sensor_outputs`, every sensor value). The sample time is one physics step.
    """
    mujoco.mj_forward(model, data)
    outs = outputs if outputs is not None else sensor_outputs(model, data)
    step = step_jacobians(model, data, actuators, eps)
    names = input_names or tuple(model.actuator(int(i)).name for i in actuators)
    return sampled_state_space(step, outs, names)


def linearize(contact_model: str = "MB_shear", parameters: Mapping[str, object] | None = None,
              *, tuning=None, eps: float = FD_EPS, settled_cache: bool = True) -> LinearModel:
    """The settled occupant linearised about its static equilibrium.

    Parameters as in :func:`seatmodel.simulate` (``parameters``: FMU-named, e.g.
    ``body.mass``, ``solver.dt``; ``tuning``: the calibration hook; ``settled_cache``: the
    settled-state cache of :class:`~seatmodel.simulator.Simulator`, the same model either
    way). Inputs: the six seat accelerations :data:`~seatmodel.interface.INPUT_NAMES` (m/s2,
    rad/s2); outputs: the 72 :data:`~seatmodel.interface.OUTPUT_NAMES` (contract units) as
    deviations from their values at t = 0; sample time ``solver.dt`` (s). The output map is
    linearised by central finite differences about the equilibrium sensor rows.
    """
    from .simulator import Simulator

    sim = Simulator(parameters, contact_model=contact_model, tuning=tuning,
                    settled_cache=settled_cache)
    return linearize_simulator(sim, eps=eps)


def linearize_simulator(sim, *, eps: float = FD_EPS) -> LinearModel:
    """:func:`linearize` of an existing :class:`~seatmodel.simulator.Simulator` (settled
    once, e.g. also run in time); it is reset to t = 0 first and left there."""
    from .scene import DRIVE_ACTUATORS

    sim.reset()
    m, d = sim.model, sim.data
    drive = [m.actuator(n).id for n in DRIVE_ACTUATORS]
    outs = output_map_jacobians(sim.outmap, d.sensordata.copy(), OUTPUT_NAMES)
    lm = linearize_mujoco(m, d, drive, outs, input_names=INPUT_NAMES, eps=eps)
    sim.reset()
    return lm


# -- comparison with the random-input estimate -----------------------------------------

@dataclass(frozen=True)
class Agreement:
    """Linear model against the H1 estimate of a run, one output per input.

    ``magnitude_error_pct``: max over the compared bins of ``| |H1| / |H_lin| - 1 |`` in %;
    ``phase_error_deg``: max of ``|angle(H1 / H_lin)|``; bins: those in ``band`` with
    coherence above the threshold (``n_bins`` of ``n_band``).
    """

    output: str
    input: str
    magnitude_error_pct: float
    phase_error_deg: float
    n_bins: int
    n_band: int
    min_coherence: float


def h1_agreement(model: LinearModel, run, outputs: Sequence[str], input: str, *,
                 band: tuple[float, float] = (0.5, 12.0),
                 coherence_min: float = 0.95) -> list[Agreement]:
    """Compare :meth:`LinearModel.transmissibility` with the H1 estimate
    (:func:`seatmodel.analysis.transmissibility`) of ``run`` (a Result or a mapping of
    signals sampled at ``1 / model.dt``) at the estimate's frequency bins."""
    from .analysis import transmissibility

    fs = 1.0 / model.dt
    x = np.asarray(run[input], dtype=float)
    out = []
    for name in outputs:
        f, h, coh = transmissibility(x, np.asarray(run[name], dtype=float), fs)
        in_band = (f >= band[0]) & (f <= band[1])
        sel = in_band & (coh > coherence_min)
        h_lin = model.transmissibility(f[sel], name, input)
        ratio = h[sel] / h_lin
        mag = float(np.max(np.abs(np.abs(ratio) - 1.0)) * 100) if sel.any() else math.nan
        ph = float(np.max(np.abs(np.degrees(np.angle(ratio))))) if sel.any() else math.nan
        out.append(Agreement(name, input, mag, ph, int(sel.sum()), int(in_band.sum()),
                             float(np.nanmin(coh[in_band]))))
    return out


LAB_FREQUENCIES_HZ = np.arange(1, 241) * 0.05
"""The bins 0.05-12 Hz of the random method's 20 s Welch segments (Hz)."""


def transmissibility_set(model: LinearModel, axis: str,
                         f: np.ndarray = LAB_FREQUENCIES_HZ) -> dict[str, tuple]:
    """:func:`seatmodel.studies.transmissibility_set` from the linear model: output name ->
    (f, H, coherence = 1) for input ``seat.a_<axis>``, the same outputs and units."""
    from .studies import AXES, LAB_ROTATION, LAB_TRANSLATION

    names = [f"{s}.a_{a}" for s in LAB_TRANSLATION for a in AXES]
    names += [f"{s}.alpha_{a}" for s in LAB_ROTATION for a in AXES]
    sub = model.select(names, [f"seat.a_{axis}"])
    h = sub.frequency_response(f)[:, :, 0]
    ones = np.ones(f.size)
    return {n: (f, h[:, i], ones) for i, n in enumerate(names)}


def summary_markdown(model: LinearModel, title: str) -> str:
    """``summary.md`` of ``seatmodel linearize``: size, kept modes, in-line peaks, the
    vertical apparent mass at 0.5 Hz."""
    from .analysis import peak

    kept = model.kept_eigenvalues()
    lines = [f"# {title}", "",
             f"- {model.n_states} states, {len(model.inputs)} inputs, {len(model.outputs)} "
             f"outputs, dt = {model.dt:g} s",
             f"- {kept.size} modes at z = 1 or slower than {SLOW_MODE_HZ:g} Hz (the seat base's "
             "rigid-body modes, the slowest controller integrators); largest |z| = "
             f"{np.abs(np.linalg.eigvals(model.A)).max():.8f}",
             "- `linear_model.npz`, `linear_model.mat`: A, B, C, D, dt, inputs, outputs, y_eq "
             "(outputs at t = 0), state_names; definitions in `docs/linear_model.md`", "",
             "| in-line transmissibility | peak gain | at (Hz) |", "|---|---|---|"]
    for ax in ("x", "y", "z"):
        curves = transmissibility_set(model, ax)
        for seg in ("pelvis", "trunk", "head"):
            fp, gp = peak(*curves[f"{seg}.a_{ax}"][:2], (0.5, 12.0))
            lines.append(f"| {seg}.a_{ax} / seat.a_{ax} | {gp:.3f} | {fp:.2f} |")
    if "seat.F_z" in model.outputs and "seat.a_z" in model.inputs:
        m_app = -model.transmissibility(np.array([0.5]), "seat.F_z", "seat.a_z")[0]
        lines += ["", f"Vertical apparent mass at 0.5 Hz: |M| = {abs(m_app):.1f} kg"]
    return "\n".join(lines) + "\n"


# -- reduction --------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Split:
    stable: tuple[np.ndarray, np.ndarray, np.ndarray]
    kept: tuple[np.ndarray, np.ndarray, np.ndarray]


def _is_stable(z, dt: float, slow_hz: float):
    """Inside the unit circle and faster than ``slow_hz`` (|ln z| / dt >= 2 pi slow_hz)."""
    za = np.asarray(z, dtype=complex)
    mag = np.abs(za)
    s = np.abs(np.log(np.where(mag > 0, za, 1e-300)))
    return (mag < 1.0) & (s >= 2.0 * math.pi * slow_hz * dt)


def _split_kept(A: np.ndarray, B: np.ndarray, C: np.ndarray, dt: float,
                slow_hz: float) -> _Split:
    """Block-diagonalise ``A`` into its stable part and the kept (rigid-body, unstable or
    slower than ``slow_hz``) block: ordered real Schur form, then ``T11 X - X T22 = -T12``."""
    t, z, n1 = sla.schur(A, output="real",
                         sort=lambda re, im: bool(_is_stable(complex(re, im), dt, slow_hz)))
    t11, t12, t22 = t[:n1, :n1], t[:n1, n1:], t[n1:, n1:]
    x = sla.solve_sylvester(t11, -t22, -t12)
    bz, cz = z.T @ B, C @ z
    b1 = bz[:n1] - x @ bz[n1:]
    c2 = cz[:, n1:] + cz[:, :n1] @ x
    return _Split((t11, b1, cz[:, :n1]), (t22, bz[n1:], c2))


def _psd_factor(p: np.ndarray) -> np.ndarray:
    """L with L L^T = p (symmetric positive semidefinite; negative rounding clipped)."""
    w, v = np.linalg.eigh(0.5 * (p + p.T))
    return v * np.sqrt(np.clip(w, 0.0, None))


@dataclass(frozen=True, eq=False)
class BalancedTruncation:
    """A reduced stable system ``(A, B, C)``, the Hankel singular values of the
    output-scaled full one (largest first) and the output scale factors (1 / H2 norm)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    hankel_singular_values: np.ndarray
    output_weights: np.ndarray


def balanced_truncation(A: np.ndarray, B: np.ndarray, C: np.ndarray, order: int,
                        normalise_outputs: bool = True) -> BalancedTruncation:
    """Square-root balanced truncation of a stable discrete system to ``order`` states.

    Gramians from ``scipy.linalg.solve_discrete_lyapunov``. With ``normalise_outputs``
    each output row is scaled to unit H2 norm before balancing (rows without response get
    weight 0); the returned ``C`` is in the original output units. Truncation error bound
    (scaled outputs, H-infinity): twice the sum of the discarded singular values.
    """
    p = sla.solve_discrete_lyapunov(A, B @ B.T)
    if normalise_outputs:
        h2 = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", C, p, C), 0.0))
        live = h2 > 1e-12 * max(h2.max(initial=0.0), 1e-300)
        weights = np.where(live, 1.0 / np.where(live, h2, 1.0), 0.0)
    else:
        weights = np.ones(C.shape[0])
    cw = C * weights[:, None]
    q = sla.solve_discrete_lyapunov(A.T, cw.T @ cw)
    lc, lo = _psd_factor(p), _psd_factor(q)
    u, s, vt = np.linalg.svd(lo.T @ lc)
    r = order
    if r and not s[r - 1] > 0:
        raise ValueError(f"order {order} exceeds the minimal order of the stable part")
    si = 1.0 / np.sqrt(s[:r])
    right = lc @ vt[:r].T * si
    left = (si[:, None] * u[:, :r].T) @ lo.T
    return BalancedTruncation(left @ A @ right, left @ B, C @ right, s, weights)


def _reachable_basis(a: np.ndarray, b: np.ndarray, rtol: float) -> np.ndarray:
    """Orthonormal basis of the subspace reached from the columns of ``b`` (block Arnoldi
    with re-orthogonalisation; directions below ``rtol`` (relative to 1 for the first
    block, to ``a``'s norm after) are dropped)."""
    n = a.shape[0]
    basis = np.zeros((n, 0))
    block, ref = b, 1.0
    while basis.shape[1] < n and block.size:
        for _ in range(2):
            block = block - basis @ (basis.T @ block)
        u, s, _ = np.linalg.svd(block, full_matrices=False)
        keep = s > rtol * ref
        if not keep.any():
            break
        new = u[:, keep]
        basis = np.hstack([basis, new])
        block = a @ new
        ref = max(np.linalg.norm(a, 2), 1e-300)
    return basis


def _minimal(A: np.ndarray, B: np.ndarray, C: np.ndarray, b_norms: np.ndarray,
             c_norms: np.ndarray, rtol: float = 1e-8
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The controllable and observable part of ``(A, B, C)``: orthogonal projections on
    the reachable subspace, then on the observable one of what remains. Each input column
    and output row is measured against its norm in the whole model (``b_norms``,
    ``c_norms``), so that a block an input or output barely touches counts as untouched."""
    if A.shape[0] == 0:
        return A, B, C
    bs = B / np.where(b_norms > 0, b_norms, 1.0)
    cs = C / np.where(c_norms > 0, c_norms, 1.0)[:, None]
    t = _reachable_basis(A, bs, rtol)
    a = t.T @ A @ t
    o = _reachable_basis(a.T, (cs @ t).T, rtol)
    basis = t @ o
    return o.T @ a @ o, basis.T @ B, C @ basis
