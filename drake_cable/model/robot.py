"""`CableRobot`: the tri-space map of one robot (joint space q, cable space l, operational
space x) and its dynamics, all in the **model file's coordinate order**.

Signs follow the paper's equations of motion (TCST 2023, eq. for the general EoM):

    M(q) q̈ + C(q, q̇) + G(q) = B(q) a,   B = [−Lᵀ, A],   a = [f; τ]

with C = C(q, q̇)q̇ (Drake's ``CalcBiasTerm``) and G the gradient of the potential energy
(= −Drake's ``CalcGravityGeneralizedForces``). Units SI, world z up, gravity −9.81 z.

For speed a control tick gets every term from one context update with :meth:`CableRobot.tick_terms`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.errors import ModelError
from drake_cable.model.cable_derivatives import (
    BODY_POINT,
    PULLEY_POINT,
    WORLD_POINT,
    cable_jacobian_derivative,
)
from drake_cable.model.cables import CableRouting, CableState, cable_jacobian_rows
from drake_cable.model.kinematics import (
    angular_jacobian_and_bias,
    body_poses,
    cable_point_jacobians,
    joint_kinematics,
    point_bias,
    point_jacobian,
    segment_points,
)
from drake_cable.model.plant import PlantInfo, build_plant
from drake_cable.model.schema import JOINT_TYPES, WORLD, RobotSpec, load_spec
from drake_cable.rotations import rotation_to_rpy


@dataclass
class TickTerms:
    """Everything one control tick needs, at one (q, v), model order.

    Attributes:
        q, v: (n,) joint positions and velocities (rad or m, rad/s or m/s).
        M: (n, n) mass matrix. C: (n,) Coriolis/centrifugal term C(q, q̇)q̇. G: (n,) gravity.
        L: (m, n) cable Jacobian ∂l/∂q. lengths: (m,) cable lengths [m].
        B: (n, m+p) actuation matrix [−Lᵀ, A].
        x: (r,) operational coordinates; J: (r, n); Jdot_v: (r,) = J̇q̇. For a pose space the
            angular rows of J and Jdot_v are world angular velocity / acceleration.
        R: (3, 3) world orientation of the operational body (pose spaces), else None.
        cable_segments: (S, 2, 3) world end points (base end first) of every cable segment.
        segment_cable: (S,) cable index of each segment.
        cable_points: (N, 3) world positions of the attachment points (pulley slots hold the
            leaving point A).
        cable_point_jacobians: (N, 3, n) translational Jacobians of the attachment points
            (zero for world and pulley points).
        link_segments: (k, 2, 3) world end points of the configured body segments.
        joint_axes: (n, 3) world axes of the joints. joint_points: (n, 3) their world points.
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    L: np.ndarray
    lengths: np.ndarray
    B: np.ndarray
    x: np.ndarray
    J: np.ndarray
    Jdot_v: np.ndarray
    R: np.ndarray | None
    cable_segments: np.ndarray
    segment_cable: np.ndarray
    cable_points: np.ndarray
    cable_point_jacobians: np.ndarray
    link_segments: np.ndarray
    joint_axes: np.ndarray
    joint_points: np.ndarray


_ORIGIN = np.zeros(3)
_MODELS_DIR = Path(__file__).resolve().parents[2] / "models"


def model_directory() -> Path:
    """The folder holding the bundled robot model files."""
    if _MODELS_DIR.is_dir():
        return _MODELS_DIR
    try:  # installed (non-editable): models are shipped as the drake_cable_models package
        import drake_cable_models

        return Path(drake_cable_models.__file__).parent
    except ImportError:  # pragma: no cover - broken install
        return _MODELS_DIR


def bundled_models() -> list[str]:
    """Names of the bundled robots (``load_robot`` accepts these)."""
    d = model_directory()
    return sorted(p.name for p in d.iterdir() if (p / f"{p.name}.yaml").is_file())


def resolve_model_path(name_or_path: str | Path) -> Path:
    """A bundled robot's name (``"bmarm"``) or a path to a model file → the file path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    candidate = model_directory() / str(name_or_path) / f"{name_or_path}.yaml"
    if candidate.is_file():
        return candidate
    raise ModelError(
        str(name_or_path),
        "",
        f"no such model file and no bundled robot of that name (bundled: {', '.join(bundled_models())})",
    )


def load_robot(name_or_path: str | Path | RobotSpec, *, time_step: float = 0.0) -> CableRobot:
    """Load a robot: a bundled name (``"bmarm"``, ``"spiderarm"``, ``"fastkit_planar"``), a
    model file path, or an already validated :class:`RobotSpec`."""
    spec = (
        name_or_path if isinstance(name_or_path, RobotSpec) else load_spec(resolve_model_path(name_or_path))
    )
    return CableRobot(spec, time_step=time_step)


def _ancestors(spec: RobotSpec, body: str) -> list[str]:
    chain = []
    while body != WORLD:
        chain.append(body)
        body = spec.bodies[spec.body_index[body]].joint.parent
    return chain


class CableRobot:
    """A cable-driven robot: model, plant and the tri-space map.

    Attributes:
        spec: the validated model. plant: the finalized ``MultibodyPlant``.
        n, m, p, r: joints, cables, direct actuators, operational dimensions.
        q_initial, q_min, q_max: (n,) from the model file.
        coordinate_names, cable_names: labels in model order.
        actuated_coordinates: (p,) indices of the directly actuated coordinates.
        cable_driven_coordinates: indices of the coordinates not directly actuated (the columns
            of L used for the manipulability measure).
        cable_affected_coordinates: indices of the coordinates the cable lengths depend on.
        link_segment_bodies: names of the bodies that carry a segment (model order).
    """

    def __init__(self, spec: RobotSpec, *, time_step: float = 0.0):
        self.spec = spec
        self.info: PlantInfo = build_plant(spec, time_step)
        self.plant = self.info.plant
        self._ctx = self.plant.CreateDefaultContext()
        self._world = self.plant.world_frame()
        self.cables = CableRouting(spec, self.info)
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
        coord_body = [b.name for b in spec.bodies for _ in JOINT_TYPES[b.joint.type]]
        actuated = [b.joint.actuated for b in spec.bodies for _ in JOINT_TYPES[b.joint.type]]
        self.actuated_coordinates = np.flatnonzero(actuated)
        self.cable_driven_coordinates = np.flatnonzero(~np.array(actuated))
        self._A = np.zeros((self.n, self.p))
        self._A[self.actuated_coordinates, np.arange(self.p)] = 1.0
        f_min = np.array([c.f_min for c in spec.cables])
        f_max = np.array([c.f_max for c in spec.cables])
        e_min = np.concatenate([b.joint.effort_min for b in spec.bodies if b.joint.actuated] or [np.zeros(0)])
        e_max = np.concatenate([b.joint.effort_max for b in spec.bodies if b.joint.actuated] or [np.zeros(0)])
        self._a_min = np.concatenate([f_min, e_min])
        self._a_max = np.concatenate([f_max, e_max])
        # Coordinates a cable segment's length depends on: the joints on the tree path between
        # the bodies at its two ends.
        affected = set()
        coords_of = {b: [i for i, cb in enumerate(coord_body) if cb == b] for b in spec.body_index}
        for s, e in zip(self.cables.segment_start_index, self.cables.segment_end_index):
            a_chain = (
                set(_ancestors(spec, self.cables.point_body[s]))
                if self.cables.point_body[s] != WORLD
                else set()
            )
            b_chain = (
                set(_ancestors(spec, self.cables.point_body[e]))
                if self.cables.point_body[e] != WORLD
                else set()
            )
            for body in a_chain ^ b_chain:
                affected.update(coords_of[body])
        self.cable_affected_coordinates = np.array(sorted(affected), dtype=int)
        # Operational point and link segments.
        op = spec.operational_space
        self._op_body = self.info.bodies[op.body]
        self._op_frame = self._op_body.body_frame()
        self._op_offset = op.offset.reshape(3, 1)
        self._op_pose = op.type == "pose"
        self._op_rows = np.array(["xyz".index(a) for a in op.axes])
        self._op_all_axes = op.axes == "xyz"
        self.link_segment_bodies = [b.name for b in spec.bodies if b.segment is not None]
        self._segment_bodies = [self.info.bodies[b.name] for b in spec.bodies if b.segment is not None]
        self._segment_points = np.array([b.segment for b in spec.bodies if b.segment is not None]).reshape(
            -1, 2, 3
        )
        self._q_key: bytes | None = None
        self._v_key: bytes | None = None
        self._init_kinematics()
        eig = np.linalg.eigvalsh(self.mass_matrix(self.q_initial))
        if not eig[0] > 1e-12 * max(eig[-1], 1e-300):
            raise ModelError(
                spec.source,
                "bodies",
                "the mass matrix is not positive definite at q_initial (smallest eigenvalue "
                f"{eig[0]:.3g}): every chain must end in a body with mass and inertia",
            )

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

    # ------------------------------------------------------------------ public model API

    def cable_state(self, q, jacobian: bool = True) -> CableState:
        """Cable kinematics at q (Drake velocity order for the Jacobians)."""
        self.set_state(q)
        return self.cables.evaluate(self._ctx, jacobian)

    def cable_lengths(self, q) -> np.ndarray:
        """(m,) cable lengths l = s1(q) [m], swivel-pulley arcs included."""
        self._set_q(q)
        return self.cables.evaluate(self._ctx, jacobian=False).lengths

    def cable_jacobian(self, q) -> np.ndarray:
        """(m, n) L = ∂l/∂q."""
        self._set_q(q)
        return self._cols(self.cables.jacobian(self._ctx))

    def cable_jacobian_fast(self, q: np.ndarray) -> np.ndarray:
        """:meth:`cable_jacobian` without input checks, for hot loops (finite differences).
        ``q`` must be a float array of shape (n,)."""
        self.plant.SetPositions(self._ctx, q if self.info.identity else self.info.to_drake_q(q))
        self._q_key = None
        return self._cols(self.cables.jacobian(self._ctx))

    def cable_generalized_force(self, q, tensions) -> np.ndarray:
        """(n,) −Lᵀf [N or N·m], model order, from the compiled kinematics (no Jacobian is
        formed); tensions ≤ 0 or NaN apply nothing, as on the simulated plant."""
        q = self._check("q", q, self.n)
        f = np.asarray(tensions, dtype=float)
        return self.cables.generalized_forces_at(q, self._kin, self._group_joint, self._group_on_path, f)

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
        self._set_q(q)
        M = self.plant.CalcMassMatrix(self._ctx)
        return M if self.info.identity else M[np.ix_(self.info.v_index, self.info.v_index)]

    def bias(self, q, v) -> np.ndarray:
        """(n,) C(q, q̇)q̇, the Coriolis and centrifugal term of the EoM's left side."""
        self.set_state(q, v)
        return self._vec(self.plant.CalcBiasTerm(self._ctx))

    def gravity(self, q) -> np.ndarray:
        """(n,) G(q), the paper's sign (∂V/∂q; e.g. +m g on an upward prismatic coordinate)."""
        self._set_q(q)
        return -self._vec(self.plant.CalcGravityGeneralizedForces(self._ctx))

    def operational_coordinates(self, q) -> np.ndarray:
        """(r,) x = s2(q): selected world position axes [m], or position + roll-pitch-yaw [rad]."""
        self._set_q(q)
        return self._operational(self._ctx)[0]

    def operational_frame(self, q) -> tuple[np.ndarray, np.ndarray | None]:
        """(x, R): the operational coordinates and, for a pose space, the body's world
        orientation (3, 3) (else None)."""
        self._set_q(q)
        return self._operational(self._ctx)

    def operational_point(self, q) -> np.ndarray:
        """(3,) world position of the operational point (all three axes) [m]."""
        self._set_q(q)
        X = self._op_body.EvalPoseInWorld(self._ctx).GetAsMatrix34()
        return X[:, :3] @ self._op_offset[:, 0] + X[:, 3]

    def operational_jacobian(self, q) -> np.ndarray:
        """(r, n) J with ẋ = J q̇; for a pose the angular rows give world angular velocity."""
        self._set_q(q)
        return self._op_jacobian()

    def operational_bias(self, q, v) -> np.ndarray:
        """(r,) J̇ q̇ (translational bias acceleration; angular rows: bias angular acceleration)."""
        self.set_state(q, v)
        return self._op_bias()

    def link_segments(self, q) -> np.ndarray:
        """(k, 2, 3) world end points of each body's configured segment (``link_segment_bodies``)."""
        self._set_q(q)
        return self._link_segments()

    def segment_jacobians(self, terms: TickTerms, index: int) -> np.ndarray:
        """(2, 3, n) Jacobians of the end points of link segment ``index`` (of
        ``link_segment_bodies``) at the tick's state, from the compiled kinematics."""
        on_path = self._ancestor_or_self[:, self._segment_joint[index]]
        seg = terms.link_segments[index]
        return np.stack(
            [
                point_jacobian(seg[e], terms.joint_axes, terms.joint_points, self._revolute, on_path)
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
        """Every term of one control tick at (q, v): M, C, G from the plant (one context
        update), the kinematics (cables, operational point, segments) from the compiled
        joint-tree kinematics."""
        self.set_state(q, v)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        ctx = self._ctx
        plant = self.plant
        M = plant.CalcMassMatrix(ctx)
        if not self.info.identity:
            M = M[np.ix_(self.info.v_index, self.info.v_index)]
        C = self._vec(plant.CalcBiasTerm(ctx))
        G = -self._vec(plant.CalcGravityGeneralizedForces(ctx))
        R, p, a, o = self.joint_kinematics(q)
        r = self.cables
        P, u, _, lengths = r._geometry(body_poses(R, p, self._group_joint))
        Jp = cable_point_jacobians(P, self._point_group, self._group_on_path, a, o, self._revolute)
        L = cable_jacobian_rows(u, Jp, r.segment_start_index, r.segment_end_index, r.segment_cable, self.m)
        B = np.empty((self.n, self.m + self.p))
        B[:, : self.m] = -L.T
        B[:, self.m :] = self._A
        Rb = R[self._op_joint]
        point = Rb @ self._op_offset[:, 0] + p[self._op_joint]
        Jt = point_jacobian(point, a, o, self._revolute, self._op_on_path)
        bias_t = point_bias(Jt, v, a, self._revolute, self._op_on_path, self._ancestor_or_self)
        if self._op_pose:
            Jw, bias_w = angular_jacobian_and_bias(
                v, a, self._revolute, self._op_on_path, self._ancestor_or_self
            )
            x = np.concatenate([point, rotation_to_rpy(Rb)])
            J = np.vstack([Jt, Jw])
            Jdot_v = np.concatenate([bias_t, bias_w])
        else:
            x, J, Jdot_v = point[self._op_rows], Jt[self._op_rows], bias_t[self._op_rows]
        segments = (
            segment_points(R, p, self._segment_joint, self._segment_points)
            if link_segments and len(self._segment_joint)
            else np.zeros((0, 2, 3))
        )
        return TickTerms(
            q=q,
            v=v,
            M=M,
            C=C,
            G=G,
            L=L,
            lengths=lengths,
            B=B,
            x=x,
            J=J,
            Jdot_v=Jdot_v,
            R=Rb if self._op_pose else None,
            cable_segments=np.stack([P[r.segment_start_index], P[r.segment_end_index]], axis=1),
            segment_cable=r.segment_cable,
            cable_points=P,
            cable_point_jacobians=Jp,
            link_segments=segments,
            joint_axes=a,
            joint_points=o,
        )

    def cable_jacobian_derivative(self, terms: TickTerms) -> np.ndarray:
        """(n, m, n) D[j, i, k] = ∂L[i, k]/∂q_j at ``terms.q`` (analytic, see
        :mod:`drake_cable.model.cable_derivatives`)."""
        r = self.cables
        return cable_jacobian_derivative(
            terms.cable_points,
            terms.cable_point_jacobians,
            self._point_kind,
            self._point_group,
            self._pulley_next,
            self._slot_F,
            self._slot_axis,
            self._slot_R,
            self._group_on_path,
            terms.joint_axes,
            self._revolute,
            self._ancestor_or_self,
            r.segment_start_index,
            r.segment_end_index,
            r.segment_cable,
            self.m,
        )

    # ------------------------------------------------------------------ helpers

    def _init_kinematics(self) -> None:
        """Joint-tree tables of the compiled kinematics (:mod:`drake_cable.model.kinematics`)
        and of :meth:`cable_jacobian_derivative`, all in model order."""
        spec = self.spec
        n = self.n
        stacks, start = {}, 0
        for b in spec.bodies:
            stacks[b.name] = list(range(start, start + b.joint.dofs))
            start += b.joint.dofs
        parent = np.full(n, -1, dtype=np.int64)
        location = np.zeros((n, 3))
        axis = np.zeros((n, 3))
        revolute = np.zeros(n, dtype=np.bool_)
        for b in spec.bodies:
            coords = stacks[b.name]
            for i, (k, (kind, ax)) in enumerate(zip(coords, JOINT_TYPES[b.joint.type])):
                axis[k, "xyz".index(ax)] = 1.0
                revolute[k] = kind == "R"
                if i == 0:
                    location[k] = b.joint.location
                    parent[k] = -1 if b.joint.parent == WORLD else stacks[b.joint.parent][-1]
                else:
                    parent[k] = coords[i - 1]
        order, done = [], set()
        while len(order) < n:  # parents first
            for k in range(n):
                if k not in done and (parent[k] < 0 or parent[k] in done):
                    order.append(k)
                    done.add(k)
        ancestor_or_self = np.zeros((n, n), dtype=np.bool_)
        for k in range(n):
            j = k
            while j >= 0:
                ancestor_or_self[j, k] = True
                j = parent[j]
        self._kin = (np.array(order, dtype=np.int64), parent, location, axis, revolute)
        self._revolute = revolute
        self._ancestor_or_self = ancestor_or_self

        def on_path(body_name):
            return ancestor_or_self[:, stacks[body_name][-1]].copy()

        def last_joint(name):
            return stacks[name][-1]

        r = self.cables
        group_names = [b.name() for b in r.group_bodies]
        self._group_joint = np.array([last_joint(g) for g in group_names], dtype=np.int64)
        self._group_on_path = np.array([on_path(g) for g in group_names]).reshape(len(group_names), n)
        op = spec.operational_space
        self._op_joint = last_joint(op.body)
        self._op_on_path = on_path(op.body)
        self._segment_joint = np.array([last_joint(b) for b in self.link_segment_bodies], dtype=np.int64)
        codes = {"world": WORLD_POINT, "body": BODY_POINT, "pulley": PULLEY_POINT}
        self._point_kind = np.array([codes[k] for k in r.point_kind], dtype=np.int64)
        self._point_group = np.array(r._point_group, dtype=np.int64)
        _, F, pulley_axis, radius = r.pulley_parameters()
        self._pulley_next = np.full(r.n_points, -1, dtype=np.int64)
        self._slot_F = np.zeros((r.n_points, 3))
        self._slot_axis = np.zeros((r.n_points, 3))
        self._slot_R = np.zeros(r.n_points)
        for k, slot in enumerate(r._pulley_slot):
            self._pulley_next[slot] = r._pulley_next[k]
            self._slot_F[slot], self._slot_axis[slot], self._slot_R[slot] = F[k], pulley_axis[k], radius[k]

    def joint_kinematics(self, q: np.ndarray):
        """(R, p, a, o) of every joint's child body at q (model order), see
        :func:`drake_cable.model.kinematics.joint_kinematics`."""
        order, parent, location, axis, revolute = self._kin
        return joint_kinematics(np.asarray(q, dtype=float), order, parent, location, axis, revolute)

    def group_poses(self, q: np.ndarray) -> np.ndarray:
        """(G, 3, 4) world poses of the bodies carrying cable attachments at q (model order)."""
        R, p, _, _ = self.joint_kinematics(q)
        return body_poses(R, p, self._group_joint)

    def _set_q(self, q) -> None:
        self.set_state(q)

    def _operational(self, ctx) -> tuple[np.ndarray, np.ndarray | None]:
        X = self._op_body.EvalPoseInWorld(ctx).GetAsMatrix34()
        R = X[:, :3]
        p = R @ self._op_offset[:, 0] + X[:, 3]
        if self._op_pose:
            return np.concatenate([p, rotation_to_rpy(R)]), R
        return (p if self._op_all_axes else p[self._op_rows]), None

    def _op_jacobian(self) -> np.ndarray:
        if self._op_pose:
            J = self.plant.CalcJacobianSpatialVelocity(
                self._ctx,
                JacobianWrtVariable.kV,
                self._op_frame,
                self._op_offset[:, 0],
                self._world,
                self._world,
            )
            J = np.vstack([J[3:], J[:3]])
        else:
            J = self.plant.CalcJacobianTranslationalVelocity(
                self._ctx, JacobianWrtVariable.kV, self._op_frame, self._op_offset, self._world, self._world
            )
            if not self._op_all_axes:
                J = J[self._op_rows]
        return self._cols(J)

    def _op_bias(self) -> np.ndarray:
        if self._op_pose:
            a = self.plant.CalcBiasSpatialAcceleration(
                self._ctx,
                JacobianWrtVariable.kV,
                self._op_frame,
                self._op_offset[:, 0],
                self._world,
                self._world,
            )
            return np.concatenate([a.translational(), a.rotational()])
        a = self.plant.CalcBiasTranslationalAcceleration(
            self._ctx, JacobianWrtVariable.kV, self._op_frame, self._op_offset, self._world, self._world
        )[:, 0]
        return a if self._op_all_axes else a[self._op_rows]

    def _link_segments(self) -> np.ndarray:
        if not self._segment_bodies:
            return np.zeros((0, 2, 3))
        X = np.array([b.EvalPoseInWorld(self._ctx).GetAsMatrix34() for b in self._segment_bodies])
        return np.einsum("kij,kpj->kpi", X[:, :, :3], self._segment_points) + X[:, None, :, 3]

    def __repr__(self) -> str:
        return f"CableRobot({self.name!r}, n={self.n}, m={self.m}, p={self.p}, r={self.r})"
