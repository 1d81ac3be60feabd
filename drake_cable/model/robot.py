"""`CableRobot`: the tri-space map of one robot (joint space q, cable space l, operational
space x) and its dynamics, all in the **model file's coordinate order**.

Signs follow the paper's equations of motion (TCST 2023, eq. for the general EoM):

    M(q) q̈ + C(q, q̇) + G(q) = B(q) a,   B = [−Lᵀ, A],   a = [f; τ]

with C = C(q, q̇)q̇ (Drake's ``CalcBiasTerm``) and G the gradient of the potential energy
(= −Drake's ``CalcGravityGeneralizedForces``). Units SI, world z up, gravity −9.81 z.

The single queries (``mass_matrix``, ``bias``, ``gravity``, ...) ask Drake's ``MultibodyPlant``.
A control tick (:meth:`CableRobot.tick_terms`, :meth:`CableRobot.update_tick_terms`) gets every
term in one compiled call: the kinematics (cables, operational space, segments) from the
joint-tree kinematics on the robot's public
:class:`~drake_cable.model.kinematic_tree.KinematicTree` and
:class:`~drake_cable.model.cable_tables.CableTables`, and M, C, G from the compiled dynamics
(:mod:`drake_cable.kernels.dynamics`), which the robot checks against its plant when it is built
(:func:`~drake_cable.model.dynamics_coverage.dynamics_coverage`); a robot they do not cover
(``dynamics_problem`` says why) gets M, C, G from one plant context update instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.errors import CableGeometryError
from drake_cable.kernels.cable_derivatives import cable_jacobian_derivative
from drake_cable.kernels.cables import cable_generalized_forces_at
from drake_cable.kernels.dynamics import WORK_COLUMNS as DYNAMICS_WORK_COLUMNS
from drake_cable.kernels.entry import compiled_entry
from drake_cable.kernels.kinematics import body_poses, joint_kinematics, point_jacobian
from drake_cable.kernels.tick import TICK_BUFFER_FIELDS, TickBuffers, TickStatic, tick_kinematics
from drake_cable.model.cable_tables import build_cable_tables
from drake_cable.model.cables import CableRouting, CableState
from drake_cable.model.dynamics_coverage import dynamics_coverage
from drake_cable.model.dynamics_tables import build_dynamics_tables
from drake_cable.model.kinematic_tree import build_kinematic_tree
from drake_cable.model.loader import load_spec
from drake_cable.model.model_checks import check_cable_geometry, check_mass_matrix, geometry_problem
from drake_cable.model.model_library import resolve_model_path
from drake_cable.model.operational_space import OperationalSpace
from drake_cable.model.plant import PlantInfo, build_plant
from drake_cable.model.schema import RobotSpec
from drake_cable.model.tick_terms import TickTerms


def load_robot(name_or_path: str | Path | RobotSpec, *, time_step: float = 0.0) -> CableRobot:
    """Load a robot: a bundled name (``"bmarm"``, ``"spiderarm"``, ``"fastkit_planar"``), a
    model file path, or an already validated :class:`RobotSpec`."""
    spec = (
        name_or_path if isinstance(name_or_path, RobotSpec) else load_spec(resolve_model_path(name_or_path))
    )
    return CableRobot(spec, time_step=time_step)


class CableRobot:
    """A cable-driven robot: model, plant and the tri-space map.

    Attributes:
        spec: the validated model. plant: the finalized ``MultibodyPlant``. info: the plant
            and the permutation between model and Drake coordinate orders.
        kinematic_tree: the joint tree (frozen arrays) of the compiled kinematics.
        cable_tables: the cable routing (frozen arrays) of the compiled cable kernels.
        cables: the cable geometry on a plant context (:class:`CableRouting`).
        operational_space: x, J, J̇q̇ and the layout of x's rows (:class:`OperationalSpace`).
        n, m, p, r: joints, cables, direct actuators, operational dimensions.
        q_initial, q_min, q_max: (n,) from the model file.
        coordinate_names, cable_names: labels in model order.
        actuated_coordinates: (p,) indices of the directly actuated coordinates.
        cable_driven_coordinates: indices of the coordinates not directly actuated (the columns
            of L used for the manipulability measure).
        cable_affected_coordinates: indices of the coordinates the cable lengths depend on.
        link_segment_bodies: names of the bodies that carry a segment (model order).
        dynamics_problem: None when the control tick's M, C, G come from the compiled dynamics
            (:mod:`drake_cable.kernels.dynamics`, checked against the plant when the robot is
            built, :func:`~drake_cable.model.dynamics_coverage.dynamics_coverage`); else why
            not, and the tick asks the Drake plant.
    """

    def __init__(self, spec: RobotSpec, *, time_step: float = 0.0):
        self.spec = spec
        self.kinematic_tree = tree = build_kinematic_tree(spec)
        self.info: PlantInfo = build_plant(spec, time_step, tree)
        self.plant = self.info.plant
        self._ctx = self.plant.CreateDefaultContext()
        self._world = self.plant.world_frame()
        self.cable_tables = tables = build_cable_tables(spec, tree)
        self._kernel_tree = tree.kernel  # writable copies for the compiled kernels
        self._kernel_tables = tables.kernel
        self._tree_arguments = tree.kernel_arguments
        self.cables = CableRouting(tables, self.info)
        self.operational_space = OperationalSpace(spec.operational_space, tree, self.info)
        self.n = spec.n
        self.m = spec.m
        self.p = spec.p
        self.r = spec.operational_space.dimension
        self.name = spec.name
        joints = [b.joint for b in spec.bodies]
        self.q_initial = np.concatenate([j.q_initial for j in joints])
        self.q_min = np.concatenate([j.q_min for j in joints])
        self.q_max = np.concatenate([j.q_max for j in joints])
        self.coordinate_names = spec.coordinate_names()
        self.cable_names = [c.name for c in spec.cables]
        actuated = np.array([spec.bodies[b].joint.actuated for b in tree.coordinate_body], dtype=bool)
        self.actuated_coordinates = np.flatnonzero(actuated)
        self.cable_driven_coordinates = np.flatnonzero(~actuated)
        self._A = np.zeros((self.n, self.p))
        self._A[self.actuated_coordinates, np.arange(self.p)] = 1.0
        f_min = np.array([c.f_min for c in spec.cables])
        f_max = np.array([c.f_max for c in spec.cables])
        e_min = np.concatenate([j.effort_min for j in joints if j.actuated] or [np.zeros(0)])
        e_max = np.concatenate([j.effort_max for j in joints if j.actuated] or [np.zeros(0)])
        self._a_min = np.concatenate([f_min, e_min])
        self._a_max = np.concatenate([f_max, e_max])
        # Coordinates a segment's length depends on: the joints on the tree path between the
        # bodies at its two ends (on one body's path to the world but not on the other's).
        affected = np.zeros(self.n, dtype=bool)
        for s, e in zip(tables.segment_start, tables.segment_end):
            affected |= tree.on_path(tables.point_body[s]) ^ tree.on_path(tables.point_body[e])
        self.cable_affected_coordinates = np.flatnonzero(affected)
        segment_bodies = [b for b in spec.bodies if b.segment is not None]
        self.link_segment_bodies = [b.name for b in segment_bodies]
        self._segment_bodies = [self.info.bodies[b.name] for b in segment_bodies]
        self._segment_points = np.array([b.segment for b in segment_bodies]).reshape(-1, 2, 3)
        self._segment_joint = np.array([tree.joint_of(b.name) for b in segment_bodies], dtype=np.int64)
        tree_kernel = self._kernel_tree
        order, parent, frame, axis, kind = self._tree_arguments
        tk = tables.kernel
        dynamics = build_dynamics_tables(spec, tree)
        self.dynamics_problem = dynamics_coverage(self.info, dynamics, self.q_initial)
        self._tick_static = TickStatic(
            order,
            parent,
            frame,
            axis,
            kind,
            tree_kernel.revolute,
            tree_kernel.ancestor_or_self,
            tk.group_joint,
            tk.group_on_path,
            *tables.geometry_arguments[:-1],
            self._A,
            *self.operational_space.kernel_arguments,
            self._segment_joint,
            np.ascontiguousarray(self._segment_points, dtype=float).reshape(-1, 2, 3),
            np.asarray(self.info.q_index, dtype=np.int64),
            np.asarray(self.info.v_index, dtype=np.int64),
            self.dynamics_problem is None,
            *dynamics.kernel_arguments[3:],
        )
        self._q_key: bytes | None = None
        self._v_key: bytes | None = None
        check_mass_matrix(spec, self.coordinate_names, self.mass_matrix(self.q_initial))
        R, p, _, _ = self.joint_kinematics(self.q_initial)
        check_cable_geometry(spec, tables, body_poses(R, p, tables.group_joint))

    # ------------------------------------------------------------------ internal state

    @property
    def context(self):
        """The robot's private plant context (positions as last set by a query)."""
        return self._ctx

    def _check(self, name: str, value, size: int) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape != (size,):
            raise ValueError(f"{self.name}: {name} must have shape ({size},), got {arr.shape}")
        return arr

    def set_state(self, q, v=None) -> None:
        """Set the private context to q (and v if given), model order."""
        q = self._check("q", q, self.n)
        key = q.tobytes()
        if key != self._q_key:
            self.plant.SetPositions(self._ctx, self.info.to_drake_q(q))
            self._q_key = key
        if v is not None:
            v = self._check("v", v, self.n)
            key = v.tobytes()
            if key != self._v_key:
                self.plant.SetVelocities(self._ctx, self.info.to_drake_v(v))
                self._v_key = key

    def _cols(self, mat: np.ndarray) -> np.ndarray:
        return mat if self.info.identity else mat[:, self.info.v_index]

    def _vec(self, vec: np.ndarray) -> np.ndarray:
        return vec if self.info.identity else vec[self.info.v_index]

    def _defined(self, q, values: np.ndarray) -> np.ndarray:
        """``values`` (cable quantities at q), or CableGeometryError naming the cable where the
        geometry is undefined at q (then they hold NaN)."""
        if not np.all(np.isfinite(values)):
            problem = self.geometry_problem(q)
            if problem is not None:
                raise CableGeometryError(f"{self.name}: {problem}")
        return values

    # ------------------------------------------------------------------ public model API

    def geometry_problem(self, q) -> str | None:
        """Why the cable geometry is undefined at q (``FIELD: cable 'c': ...``: a segment of zero
        length, a swivel pulley's next attachment on its axis or inside it), or None."""
        q = np.asarray(q, dtype=float)
        if not np.all(np.isfinite(q)):
            return None
        problem = geometry_problem(
            self.spec, self.cable_tables, self.group_poses(q), f"q = {np.round(q, 6).tolist()}"
        )
        return None if problem is None else f"{problem[0]}: {problem[1]}"

    def cable_state(self, q, jacobian: bool = True) -> CableState:
        """Cable kinematics at q (Drake velocity order for the Jacobians); raises
        :class:`~drake_cable.errors.CableGeometryError` where the geometry is undefined."""
        self.set_state(q)
        state = self.cables.evaluate(self._ctx, jacobian)
        self._defined(q, state.lengths if state.L is None else state.L)
        return state

    def cable_lengths(self, q) -> np.ndarray:
        """(m,) cable lengths l = s1(q) [m], swivel-pulley arcs included; raises
        :class:`~drake_cable.errors.CableGeometryError` where they are undefined."""
        self.set_state(q)
        return self._defined(q, self.cables.evaluate(self._ctx, jacobian=False).lengths)

    def cable_jacobian(self, q) -> np.ndarray:
        """(m, n) L = ∂l/∂q; raises :class:`~drake_cable.errors.CableGeometryError` where the
        geometry is undefined (a segment of zero length has no direction)."""
        self.set_state(q)
        return self._defined(q, self._cols(self.cables.jacobian(self._ctx)))

    def cable_jacobian_fast(self, q: np.ndarray) -> np.ndarray:
        """:meth:`cable_jacobian` without input checks, for hot loops (finite differences).
        ``q`` must be a float array of shape (n,); NaN rows where the geometry is undefined."""
        self.plant.SetPositions(self._ctx, q if self.info.identity else self.info.to_drake_q(q))
        self._q_key = None
        return self._cols(self.cables.jacobian(self._ctx))

    def cable_generalized_force(self, q, tensions) -> np.ndarray:
        """(n,) −Lᵀf [N or N·m], model order, from the compiled kinematics (no Jacobian is
        formed); tensions ≤ 0 or NaN apply nothing, as on the simulated plant."""
        q = self._check("q", q, self.n)
        f = np.asarray(tensions, dtype=float)
        t = self._kernel_tables
        return cable_generalized_forces_at(
            q, self._tree_arguments, t.group_joint, t.group_on_path, t.geometry_arguments, f
        )

    def actuation_matrix(self, q) -> np.ndarray:
        """(n, m+p) B = [−Lᵀ, A]; A selects the directly actuated coordinates."""
        return np.hstack([-self.cable_jacobian(q).T, self._A])

    def actuation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(a_min, a_max), each (m+p,): cable tension bounds [N] then effort bounds (±inf if unset)."""
        return self._a_min.copy(), self._a_max.copy()

    @property
    def direct_actuation_matrix(self) -> np.ndarray:
        """(n, p) A: column k puts τ_k on coordinate ``actuated_coordinates[k]``."""
        return self._A.copy()

    def mass_matrix(self, q) -> np.ndarray:
        """(n, n) M(q) [kg, kg·m, kg·m²]."""
        self.set_state(q)
        M = self.plant.CalcMassMatrix(self._ctx)
        return M if self.info.identity else M[np.ix_(self.info.v_index, self.info.v_index)]

    def bias(self, q, v) -> np.ndarray:
        """(n,) C(q, q̇)q̇, the Coriolis and centrifugal term of the EoM's left side."""
        self.set_state(q, v)
        return self._vec(self.plant.CalcBiasTerm(self._ctx))

    def gravity(self, q) -> np.ndarray:
        """(n,) G(q), the paper's sign (∂V/∂q; e.g. +m g on an upward prismatic coordinate)."""
        self.set_state(q)
        return -self._vec(self.plant.CalcGravityGeneralizedForces(self._ctx))

    def operational_coordinates(self, q) -> np.ndarray:
        """(r,) x = s2(q): the points' selected world axes [m], then the selected roll, pitch,
        yaw [rad] (see :mod:`drake_cable.model.operational_space`)."""
        self.set_state(q)
        return self.operational_space.coordinates_from_plant(self._ctx)[0]

    def operational_frame(self, q) -> tuple[np.ndarray, np.ndarray | None]:
        """(x, R): the operational coordinates and, for a space with orientation rows, the
        oriented frame's world orientation (3, 3) (else None)."""
        self.set_state(q)
        return self.operational_space.coordinates_from_plant(self._ctx)

    def operational_frames(self, q_rows) -> tuple[np.ndarray, np.ndarray | None]:
        """(x (N, r), R (N, 3, 3) or None): :meth:`operational_frame` of each row of q_rows
        (N, n), model order, with the same values; one Drake pose per row, the rest batched
        where the space allows it (:meth:`OperationalSpace.coordinates_from_poses`)."""
        q_rows = np.asarray(q_rows, dtype=float)
        if q_rows.ndim != 2 or q_rows.shape[1] != self.n:
            raise ValueError(f"{self.name}: q_rows must have shape (N, {self.n}), got {q_rows.shape}")
        space = self.operational_space
        body = space.pose_body
        N = len(q_rows)
        if body is None or N == 0:
            frames = [self.operational_frame(q) for q in q_rows]
            x = np.array([f[0] for f in frames]).reshape(N, self.r)
            R = np.array([f[1] for f in frames]) if space.has_orientation and N else None
            return x, R
        X_t = np.empty((N, 4, 3))  # the poses column-major, as GetAsMatrix34 returns them
        for k, q in enumerate(q_rows):
            self.set_state(q)
            X_t[k] = body.EvalPoseInWorld(self._ctx).GetAsMatrix34().T
        x, R = space.coordinates_from_poses(X_t.transpose(0, 2, 1))
        return x, (None if R is None else np.ascontiguousarray(R))

    def operational_point(self, q) -> np.ndarray:
        """(3,) world position of the (first) operational point (all three axes) [m]."""
        self.set_state(q)
        return self.operational_space.point_from_plant(self._ctx)

    def operational_points(self, q) -> np.ndarray:
        """(k, 3) world positions of all operational points (all three axes) [m]."""
        self.set_state(q)
        return self.operational_space.points_from_plant(self._ctx)

    def operational_jacobian(self, q) -> np.ndarray:
        """(r, n) J with ẋ = J q̇ for the point rows; orientation rows give world angular velocity."""
        self.set_state(q)
        return self.operational_space.jacobian_from_plant(self._ctx)

    def operational_bias(self, q, v) -> np.ndarray:
        """(r,) J̇ q̇ (translational bias accelerations; orientation rows: bias angular acceleration)."""
        self.set_state(q, v)
        return self.operational_space.bias_from_plant(self._ctx)

    def link_segments(self, q) -> np.ndarray:
        """(k, 2, 3) world end points of each body's configured segment (``link_segment_bodies``)."""
        self.set_state(q)
        if not self._segment_bodies:
            return np.zeros((0, 2, 3))
        X = np.array([b.EvalPoseInWorld(self._ctx).GetAsMatrix34() for b in self._segment_bodies])
        return np.einsum("kij,kpj->kpi", X[:, :, :3], self._segment_points) + X[:, None, :, 3]

    def segment_jacobians(self, terms: TickTerms, index: int) -> np.ndarray:
        """(2, 3, n) Jacobians of the end points of link segment ``index`` (of
        ``link_segment_bodies``) at the tick's state, from the compiled kinematics."""
        tree = self._kernel_tree
        on_path = tree.ancestor_or_self[:, self._segment_joint[index]]
        seg = terms.link_segments[index]
        return np.stack(
            [
                point_jacobian(seg[e], terms.joint_axes, terms.joint_points, tree.revolute, on_path)
                for e in (0, 1)
            ]
        )

    def body_point_jacobian(self, body: str, points_B: np.ndarray) -> np.ndarray:
        """(k, 3, n) translational Jacobians of points (k, 3) fixed in ``body``, at the state
        last set (call after a query at the q of interest)."""
        frame = self.info.bodies[body].body_frame()
        pts = np.asarray(points_B, dtype=float).reshape(-1, 3)
        J = self.plant.CalcJacobianTranslationalVelocity(
            self._ctx, JacobianWrtVariable.kV, frame, pts.T, self._world, self._world
        )
        return self._cols(J).reshape(len(pts), 3, self.n)

    def tick_terms(self, q, v, *, link_segments: bool = True) -> TickTerms:
        """Every term of one control tick at (q, v), in fresh arrays: the kinematics (cables,
        operational space, segments) and M, C, G from the compiled joint-tree kernels
        (:func:`drake_cable.kernels.tick.tick_kinematics`; M, C, G from the plant, one context
        update, where :attr:`dynamics_problem` says the compiled dynamics do not cover it)."""
        q = self._check("q", q, self.n)
        v = self._check("v", v, self.n)
        return self.update_tick_terms(self.tick_workspace(link_segments=link_segments), q, v)

    def tick_workspace(self, *, link_segments: bool = True) -> TickTerms:
        """A :class:`TickTerms` whose arrays :meth:`update_tick_terms` overwrites at every tick
        (``link_segments=False``: no body segments, ``link_segments`` stays empty)."""
        n, m, r = self.n, self.m, self.r
        t = self._kernel_tables
        N, S, G = len(t.point_kind), len(t.segment_start), len(t.group_joint)
        k = len(self._segment_joint) if link_segments else 0
        arrays = {
            "x_drake": np.zeros(2 * n),
            "R": np.zeros((n, 3, 3)),
            "p": np.zeros((n, 3)),
            "joint_axes": np.zeros((n, 3)),
            "joint_points": np.zeros((n, 3)),
            "X": np.zeros((G, 3, 4)),
            "P": np.zeros((N, 3)),
            "u": np.zeros((S, 3)),
            "seg_len": np.zeros(S),
            "lengths": np.zeros(m),
            "Jp": np.zeros((N, 3, n)),
            "L": np.zeros((m, n)),
            "B": np.zeros((n, m + self.p)),
            "x": np.zeros(r),
            "J": np.zeros((r, n)),
            "Jdot_v": np.zeros(r),
            "R_op": np.eye(3),
            "cable_segments": np.zeros((S, 2, 3)),
            "link_segments": np.zeros((k, 2, 3)),
            "Jt": np.zeros((3, n)),
            "bias_t": np.zeros(3),
            "Jw": np.zeros((3, n)),
            "bias_w": np.zeros(3),
            "point": np.zeros(3),
            "angles": np.zeros(3),
            "M": np.zeros((n, n)),
            "C": np.zeros(n),
            "G": np.zeros(n),
            "dynamics_work": np.zeros((n, DYNAMICS_WORK_COLUMNS)),
        }
        q, v = np.zeros(n), np.zeros(n)
        buffers = TickBuffers(*(arrays[name] for name in TICK_BUFFER_FIELDS))
        return TickTerms(
            q=q,
            v=v,
            M=arrays["M"],
            C=arrays["C"],
            G=arrays["G"],
            L=arrays["L"],
            lengths=arrays["lengths"],
            B=arrays["B"],
            x=arrays["x"],
            J=arrays["J"],
            Jdot_v=arrays["Jdot_v"],
            R=arrays["R_op"] if self.operational_space.has_orientation else None,
            cable_segments=arrays["cable_segments"],
            segment_cable=t.segment_cable,
            cable_points=arrays["P"],
            cable_point_jacobians=arrays["Jp"],
            link_segments=arrays["link_segments"],
            joint_axes=arrays["joint_axes"],
            joint_points=arrays["joint_points"],
            buffers=buffers,
            x_drake=arrays["x_drake"],
            kinematics=compiled_entry(tick_kinematics, self._tick_static, buffers, q, v),
            static=self._tick_static,
        )

    def update_tick_terms(self, terms: TickTerms, q: np.ndarray | None, v: np.ndarray | None) -> TickTerms:
        """Overwrite ``terms`` (from :meth:`tick_workspace`) with the terms at (q, v) and return
        it: one compiled call for the kinematics and, where they cover the robot
        (:attr:`dynamics_problem` is None), the compiled M, C, G, written into the workspace's
        arrays; else M, C, G from one plant context update, copied into the same arrays.
        ``q`` and ``v`` (n,) are copied into the workspace's own ``terms.q``, ``terms.v`` (None:
        they are there already; the control tick's path: no other checks)."""
        if q is not None:
            np.copyto(terms.q, q)
        if v is not None:
            np.copyto(terms.v, v)
        terms.cables_finite = terms.kinematics(self._tick_static, terms.buffers, terms.q, terms.v)
        if self.dynamics_problem is None:
            return terms
        ctx = self._ctx
        plant = self.plant
        plant.SetPositionsAndVelocities(ctx, terms.x_drake)
        self._q_key = self._v_key = None
        if self.info.identity:
            terms.M[:] = plant.CalcMassMatrix(ctx)
            terms.C[:] = plant.CalcBiasTerm(ctx)
            terms.G[:] = -plant.CalcGravityGeneralizedForces(ctx)
        else:
            index = self.info.v_index
            terms.M[:] = plant.CalcMassMatrix(ctx)[np.ix_(index, index)]
            terms.C[:] = plant.CalcBiasTerm(ctx)[index]
            terms.G[:] = -plant.CalcGravityGeneralizedForces(ctx)[index]
        return terms

    def cable_jacobian_derivative(self, terms: TickTerms) -> np.ndarray:
        """(n, m, n) D[j, i, k] = ∂L[i, k]/∂q_j at ``terms.q`` (analytic, see
        :mod:`drake_cable.kernels.cable_derivatives`)."""
        t = self._kernel_tables
        tree = self._kernel_tree
        return cable_jacobian_derivative(
            terms.cable_points,
            terms.cable_point_jacobians,
            t.point_kind,
            t.point_group,
            t.slot_next,
            t.slot_F,
            t.slot_axis,
            t.slot_radius,
            t.group_on_path,
            terms.joint_axes,
            tree.revolute,
            tree.ancestor_or_self,
            t.segment_start,
            t.segment_end,
            t.segment_cable,
            self.m,
        )

    def joint_kinematics(self, q: np.ndarray):
        """(R, p, a, o) of every joint's child body at q (model order), see
        :func:`drake_cable.kernels.kinematics.joint_kinematics`."""
        order, parent, frame, axis, kind = self._tree_arguments
        return joint_kinematics(np.asarray(q, dtype=float), order, parent, frame, axis, kind)

    def group_poses(self, q: np.ndarray) -> np.ndarray:
        """(G, 3, 4) world poses of the bodies carrying cable attachments at q (model order)."""
        R, p, _, _ = self.joint_kinematics(q)
        return body_poses(R, p, self._kernel_tables.group_joint)

    def __repr__(self) -> str:
        return f"CableRobot({self.name!r}, n={self.n}, m={self.m}, p={self.p}, r={self.r})"
