"""The emulated arm's physics, free of the systems framework: the robot's rigid-body dynamics
driven by position-controlled winches and elastic cables, stepped with a fixed step h.

Model (``docs/hardware_mode.md``), all vectors in the robot model's coordinate order:

* winches: each winch length l_w follows the commanded length l_cmd with a first-order lag τ_w,
  l̇_w = (l_cmd − l_w)/τ_w, integrated exactly over a step for a command held over it:
  l_w ← l_cmd + (l_w − l_cmd)·exp(−h/τ_w);
* elastic cables: f = clip(f_ff + k (l(q) − l_w) + c (l̇(q) − l̇_w), 0, f_limit)
  (:func:`winch_tensions`), f_ff the command's feed-forward tension, l̇(q) = L(q) q̇;
* the command's joint efforts τ act directly on the directly actuated joints (hybrid robots);
* viscous joint friction D = d·I (optional);
* the dynamics M q̈ + C + G = −Lᵀf + A τ − D q̇ with the tensions of the step's start, by
  semi-implicit (symplectic) Euler with the friction implicit:

      (M + h D) v⁺ = M v + h (−Lᵀf + A τ − C − G),   q⁺ = q + h v⁺,

  which is the scheme of Drake's discrete MultibodyPlant without contact (the emulator used
  that plant before, through the systems framework: 240 µs per 1 ms step on the development
  machine, against ~25 µs for this step, so the arm keeps real time on slow machines). M, C, G
  come from Drake; the cable lengths, L, the tensions and the step are two compiled kernels.

Units SI: m, s, N, N·m, kg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from drake_cable.kernels.cables import cable_geometry, cable_jacobian_rows
from drake_cable.kernels.kinematics import body_poses, cable_point_jacobians, joint_kinematics

__all__ = ["ArmPhysics", "ArmSample", "ArmState", "winch_tensions"]


def winch_tensions(
    lengths, length_rates, winch_lengths, winch_rates, feed_forward, stiffness, damping, limit
) -> np.ndarray:
    """Cable tensions of position-controlled winches with elastic cables [N]:

    f = clip(f_ff + k (l − l_w) + c (l̇ − l̇_w), 0, limit)

    with l, l̇ the cable lengths [m] and rates [m/s] of the arm's configuration, l_w, l̇_w the winch
    lengths and rates, k [N/m], c [N·s/m]. Cables only pull (f ≥ 0); a NaN tension becomes 0.
    """
    f = (
        np.asarray(feed_forward, dtype=float)
        + stiffness * (np.asarray(lengths) - np.asarray(winch_lengths))
        + damping * (np.asarray(length_rates) - np.asarray(winch_rates))
    )
    f = np.clip(f, 0.0, limit)
    f[np.isnan(f)] = 0.0
    return f


@njit(cache=True)
def _cable_forces(q, v, winch, command, tree, revolute, group_joint, group_on_path, tables, params):
    """(lengths, L, f, stretch) at (q, v) with winch lengths l_w and the command (module
    docstring); ``tree``: :attr:`KinematicTree.kernel_arguments`, ``tables``:
    :attr:`CableTables.geometry_arguments`, ``params`` = [τ_w, k, c, f_limit]."""
    order, parent, frame, axis, kind = tree
    R, p, a, o = joint_kinematics(q, order, parent, frame, axis, kind)
    X = body_poses(R, p, group_joint)
    P, u, _, lengths = cable_geometry(X, *tables)
    Jp = cable_point_jacobians(P, tables[0], group_on_path, a, o, revolute)
    L = cable_jacobian_rows(u, Jp, tables[9], tables[10], tables[11], tables[12])
    m = lengths.shape[0]
    tau_w, k, c, limit = params[0], params[1], params[2], params[3]
    rates = L @ v
    f = np.empty(m)
    stretch = np.empty(m)
    for i in range(m):
        stretch[i] = lengths[i] - winch[i]
        winch_rate = (command[i] - winch[i]) / tau_w
        fi = command[m + i] + k * stretch[i] + c * (rates[i] - winch_rate)
        if not fi > 0.0:  # also NaN
            fi = 0.0
        f[i] = min(fi, limit)
    return lengths, L, f, stretch


@njit(cache=True)
def _step(q, v, winch, command, M_d, C_d, minus_G_d, v_index, L, f, actuated, h, friction, decay):
    """One semi-implicit Euler step (module docstring): (q⁺, v⁺, l_w⁺). M_d, C_d and −G_d are
    Drake's (its velocity order); model coordinate i is Drake velocity v_index[i]."""
    n = q.shape[0]
    m = winch.shape[0]
    M = np.empty((n, n))
    C = np.empty(n)
    G = np.empty(n)
    for i in range(n):
        C[i] = C_d[v_index[i]]
        G[i] = -minus_G_d[v_index[i]]
        for j in range(n):
            M[i, j] = M_d[v_index[i], v_index[j]]
    rhs = M @ v - h * (L.T @ f + C + G)
    for k in range(actuated.shape[0]):
        e = command[2 * m + k]
        if np.isfinite(e):
            rhs[actuated[k]] += h * e
    if friction > 0.0:
        for i in range(n):
            M[i, i] += h * friction
    v_new = np.linalg.solve(M, rhs)
    q_new = q + h * v_new
    winch_new = command[:m] + (winch - command[:m]) * decay
    return q_new, v_new, winch_new


@njit(cache=True)
def _step_and_forces(
    q,
    v,
    winch,
    command,
    M_d,
    C_d,
    minus_G_d,
    v_index,
    L,
    f,
    actuated,
    h,
    friction,
    decay,
    tree,
    revolute,
    group_joint,
    group_on_path,
    tables,
    params,
):
    """:func:`_step`, then :func:`_cable_forces` at the new state (one compiled call)."""
    q1, v1, w1 = _step(q, v, winch, command, M_d, C_d, minus_G_d, v_index, L, f, actuated, h, friction, decay)
    lengths, L1, f1, stretch = _cable_forces(
        q1, v1, w1, command, tree, revolute, group_joint, group_on_path, tables, params
    )
    return q1, v1, w1, lengths, L1, f1, stretch


@dataclass(frozen=True)
class ArmState:
    """A snapshot of :class:`ArmPhysics` (its arrays are never changed in place, so holding the
    references is enough): step count, q, v, l_w, the command and the forces at that state."""

    steps: int
    q: np.ndarray
    v: np.ndarray
    winch: np.ndarray
    command: np.ndarray
    forces: tuple | None


@dataclass
class ArmSample:
    """What the arm's sensors see at one instant (model order).

    Attributes:
        t: arm time [s].
        q, v: (n,) joint positions and velocities.
        winch_lengths: (m,) l_w [m] (the encoders' raw values).
        tensions: (m,) the tensions acting over the step that starts here [N].
        stretch: (m,) l(q) − l_w [m].
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    winch_lengths: np.ndarray
    tensions: np.ndarray
    stretch: np.ndarray


class ArmPhysics:
    """The arm's state (q, v, l_w), its command (l_cmd, f_ff, τ) and the step (module docstring).

    Args:
        robot: the arm's own :class:`~drake_cable.model.robot.CableRobot` (not shared with a
            controller in another thread: a robot holds a private context).
        config: an :class:`~drake_cable.config.hardware.EmulatorConfig` (step, winch lag, cable
            stiffness and damping, tension limit, joint friction).
        q_initial: (n,) start configuration; the arm starts at rest.
        command: (2m + p,) the initial [l_cmd; f_ff; τ].
    """

    def __init__(self, robot, config, q_initial, command):
        self.robot = robot
        self.config = config
        self.h = float(config.time_step)
        self._decay = math.exp(-self.h / config.winch_time_constant)
        self._m, self._p, self._n = robot.m, robot.p, robot.n
        self._actuated = np.asarray(robot.actuated_coordinates, dtype=np.int64)
        self._friction = float(config.joint_friction)
        self._params = np.array(
            [config.winch_time_constant, config.cable_stiffness, config.cable_damping, config.tension_limit],
            dtype=float,
        )
        # the robot's kinematic tree and cable tables for the compiled kernels (model order)
        tree, cables = robot.kinematic_tree.kernel, robot.cable_tables.kernel
        self._tables = (
            tree.kernel_arguments,
            tree.revolute,
            cables.group_joint,
            cables.group_on_path,
            cables.geometry_arguments,
        )
        # the arm's own plant context (Drake order) for M, C, G
        self._plant = robot.plant
        self._context = robot.plant.CreateDefaultContext()
        info = robot.info
        self._x_index = np.concatenate([info.q_index, robot.plant.num_positions() + info.v_index])
        self._v_index = np.asarray(info.v_index, dtype=np.int64)
        self._x = np.zeros(len(self._x_index))
        self.reset(q_initial, command)

    def reset(self, q_initial, command) -> None:
        """Time 0, rest at ``q_initial``, winches at l(q_initial), the given command."""
        self.q = np.array(q_initial, dtype=float)
        self.v = np.zeros(self._n)
        self.steps = 0
        self.winch = self.robot.cable_lengths(self.q).copy()
        self.set_command(command)

    @property
    def time(self) -> float:
        """Arm time [s] = steps · h."""
        return self.steps * self.h

    def state(self) -> ArmState:
        """A snapshot to :meth:`restore` later (e.g. to redo steps after a new command)."""
        return ArmState(self.steps, self.q, self.v, self.winch, self.command, self._cache)

    def restore(self, state: ArmState) -> None:
        """Go back (or forward) to a snapshot."""
        self.steps, self.q, self.v, self.winch = state.steps, state.q, state.v, state.winch
        self.command = state.command
        self._cache = state.forces
        self._sample = None

    def set_command(self, command) -> None:
        """[l_cmd (m); f_ff (m); τ (p)], held until the next call."""
        self.command = np.array(command, dtype=float)
        self._cache = None
        self._sample = None

    def _forces(self):
        """(terms, f, stretch) at the current state and command (computed once per state and
        command: a status sample and the following step share them)."""
        if self._cache is None:
            self._cache = self._compute_forces()
        return self._cache

    def _compute_forces(self):
        """(lengths, L, f, stretch) at the current state and command."""
        return _cable_forces(self.q, self.v, self.winch, self.command, *self._tables, self._params)

    def sample(self) -> ArmSample:
        """The sensors' view of the current state (computed once per state)."""
        if self._sample is None:
            _, _, f, stretch = self._forces()
            self._sample = ArmSample(self.time, self.q.copy(), self.v.copy(), self.winch.copy(), f, stretch)
        return self._sample

    def step(self) -> None:
        """Advance one step h under the current command."""
        _, L, f, _ = self._forces()
        plant, context, x = self._plant, self._context, self._x
        n = self._n
        x[self._x_index[:n]] = self.q
        x[self._x_index[n:]] = self.v
        plant.SetPositionsAndVelocities(context, x)
        self.q, self.v, self.winch, *forces = _step_and_forces(
            self.q,
            self.v,
            self.winch,
            self.command,
            plant.CalcMassMatrix(context),
            plant.CalcBiasTerm(context),
            plant.CalcGravityGeneralizedForces(context),
            self._v_index,
            L,
            f,
            self._actuated,
            self.h,
            self._friction,
            self._decay,
            *self._tables,
            self._params,
        )
        self.steps += 1
        self._sample = None
        self._cache = tuple(forces)

    def advance_to(self, t: float) -> int:
        """Step while the next step ends at or before ``t`` [s]; returns the steps taken."""
        target = math.floor(t / self.h + 1e-9)
        taken = 0
        while self.steps < target:
            self.step()
            taken += 1
        return taken
