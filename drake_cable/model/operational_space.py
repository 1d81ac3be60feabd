"""`OperationalSpace`: the operational coordinates x = s2(q), their Jacobian J and bias J̇q̇.

x stacks the **point rows** (each operational point's selected world axes, points in order)
and then the **orientation rows** (the selected roll, pitch, yaw of the oriented frame's world
orientation R_WF, R = Rz(yaw)·Ry(pitch)·Rx(roll)). J's point rows are the points' world
translational Jacobians; its orientation rows are the **world angular velocity** components
ω_x (roll row), ω_y (pitch row), ω_z (yaw row), not angle rates, and J̇q̇ likewise (bias
translational and angular accelerations). Column order is the model's (v = q̇).

Two evaluations of the same quantities: the compiled joint-tree kinematics of every control
tick (:func:`drake_cable.kernels.tick.tick_kinematics` with
:attr:`OperationalSpace.kernel_arguments`), and the ``from_plant`` methods from a Drake plant
context (single queries, and the tests' oracle).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_cable.model.kinematic_tree import KinematicTree
from drake_cable.model.plant import PlantInfo
from drake_cable.model.schema import ANGLES, OperationalSpaceSpec
from drake_cable.rotations import rotation_to_rpy

_AXIS = {"x": 0, "y": 1, "z": 2}


class OperationalSpace:
    """The operational space of one robot (see the module docstring).

    Attributes:
        spec: the model's operational space.
        r: its dimension.
        point_rows: per point, the world axes (indices 0-2) it contributes, in x order.
        position_rows: (·,) indices into x of all point rows.
        orientation_rows: (·,) indices into x of the orientation rows.
        orientation_axes: (·,) the angle of each orientation row: 0 roll (ω_x), 1 pitch
            (ω_y), 2 yaw (ω_z).
        has_orientation: whether x has orientation rows.
        is_pose: the full pose [p_x, p_y, p_z, roll, pitch, yaw] of one point (r = 6).
        tracking_orientation: the ``orientation`` argument of
            :func:`~drake_cable.control.tracking.tracking_error` for this space: True for a pose,
            else (orientation_rows, orientation_axes) (no rows: no orientation error).
        labels: one label per row (``x`` or ``points[1].x``; ``roll``, ``pitch``, ``yaw``).
        error_labels: one label per row of the tracking error (``rot_x``, ``rot_y``, ``rot_z``
            for the rotation-vector rows).
    """

    def __init__(self, spec: OperationalSpaceSpec, tree: KinematicTree, info: PlantInfo):
        self.spec = spec
        self.r = spec.dimension
        self._tree = tree.kernel  # writable copies for the compiled kernels
        self._info = info
        self.point_rows = [np.array([_AXIS[a] for a in pt.axes], dtype=int) for pt in spec.points]
        n_pos = sum(len(rows) for rows in self.point_rows)
        self.position_rows = np.arange(n_pos)
        self.orientation_rows = np.arange(n_pos, self.r)
        self.orientation_axes = np.array([ANGLES.index(a) for a in spec.angles], dtype=int)
        self.has_orientation = bool(spec.angles)
        self.is_pose = spec.type == "pose" and len(spec.points[0].axes) == 3 and len(spec.angles) == 3
        self.tracking_orientation = True if self.is_pose else (self.orientation_rows, self.orientation_axes)
        self._all_axes = len(spec.points) == 1 and spec.points[0].axes == "xyz" and not spec.angles
        many = len(spec.points) > 1
        self.labels = [
            f"points[{i}].{a}" if many else a for i, pt in enumerate(spec.points) for a in pt.axes
        ] + list(spec.angles)
        self.error_labels = self.labels[:n_pos] + [f"rot_{'xyz'[k]}" for k in self.orientation_axes]
        self._point_joint = [tree.joint_of(pt.body) for pt in spec.points]
        self._point_on_path = [tree.ancestor_or_self[:, k].copy() for k in self._point_joint]
        self._offsets = [pt.offset.copy() for pt in spec.points]
        self._offset_columns = [pt.offset.reshape(3, 1) for pt in spec.points]
        self._orientation_joint = tree.joint_of(spec.body)
        self._orientation_on_path = tree.ancestor_or_self[:, self._orientation_joint].copy()
        self._rotation = spec.rotation
        self._point_frames = [info.bodies[pt.body].body_frame() for pt in spec.points]
        self._point_bodies = [info.bodies[pt.body] for pt in spec.points]
        self._orientation_body = info.bodies[spec.body]
        self._world = info.plant.world_frame()
        n = tree.n
        row_point = [i for i, rows in enumerate(self.point_rows) for _ in rows]
        #: The arguments of :func:`drake_cable.kernels.tick.tick_kinematics` for this space:
        #: per point its joint, offset and path to the world; per point row its point and axis;
        #: the oriented frame's joint, path, fixed rotation (and whether there is one) and the
        #: angle of each orientation row (empty: no orientation rows).
        self.kernel_arguments = (
            np.array(self._point_joint, dtype=np.int64),
            np.array(self._offsets, dtype=float).reshape(-1, 3),
            np.array(self._point_on_path, dtype=np.bool_).reshape(-1, n),
            np.array(row_point, dtype=np.int64),
            np.concatenate(self.point_rows + [np.zeros(0, dtype=int)]).astype(np.int64),
            int(self._orientation_joint),
            self._orientation_on_path.copy(),
            np.eye(3) if self._rotation is None else np.array(self._rotation, dtype=float),
            self._rotation is not None,
            self.orientation_axes.astype(np.int64) if self.has_orientation else np.zeros(0, dtype=np.int64),
        )

    # ------------------------------------------------------------------ Drake plant

    def _columns(self, J: np.ndarray) -> np.ndarray:
        return J if self._info.identity else J[:, self._info.v_index]

    def _orientation_from_plant(self, context) -> np.ndarray:
        R = self._orientation_body.EvalPoseInWorld(context).GetAsMatrix34()[:, :3]
        return R if self._rotation is None else R @ self._rotation

    def coordinates_from_plant(self, context) -> tuple[np.ndarray, np.ndarray | None]:
        """(x, R_WF or None) at the configuration in the plant ``context``."""
        body = self.pose_body
        if body is not None:  # one pose: the batched arithmetic on a batch of one
            x, R_op = self.coordinates_from_poses(body.EvalPoseInWorld(context).GetAsMatrix34()[None])
            return x[0], (None if R_op is None else R_op[0])
        parts = []
        for body, offset, rows in zip(self._point_bodies, self._offsets, self.point_rows):
            X = body.EvalPoseInWorld(context).GetAsMatrix34()
            parts.append((X[:, :3] @ offset + X[:, 3])[rows])
        R_op = None
        if self.has_orientation:
            R_op = self._orientation_from_plant(context)
            parts.append(rotation_to_rpy(R_op)[self.orientation_axes])
        return np.concatenate(parts), R_op

    @property
    def pose_body(self):
        """The body whose world pose alone gives x (one point, and a full pose or no angles:
        :meth:`coordinates_from_poses` applies), else None."""
        if len(self._point_bodies) == 1 and (self.is_pose or not self.spec.angles):
            return self._point_bodies[0]
        return None

    def coordinates_from_poses(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """(x (N, r), R_WF (N, 3, 3) or None) from the world poses X (N, 3, 4) of
        :attr:`pose_body`, row by row the arithmetic of :meth:`coordinates_from_plant` (stacked
        ``matmul``: the same BLAS call per slice, so X's slices should be column-major, as
        ``GetAsMatrix34`` returns them)."""
        R = X[:, :, :3]
        point = np.matmul(R, self._offset_columns[0][:, 0]) + X[:, :, 3]
        if self.is_pose:
            R_op = R if self._rotation is None else np.matmul(R, self._rotation)
            angles = np.array([rotation_to_rpy(R_k) for R_k in R_op]).reshape(len(X), 3)
            return np.concatenate([point, angles], axis=1), R_op
        return (point if self._all_axes else point[:, self.point_rows[0]]), None

    def point_from_plant(self, context) -> np.ndarray:
        """(3,) world position of the first operational point (all axes; for an orientation
        space, of the oriented frame's origin) [m]."""
        if self.spec.points:
            X = self._point_bodies[0].EvalPoseInWorld(context).GetAsMatrix34()
            return X[:, :3] @ self._offset_columns[0][:, 0] + X[:, 3]
        X = self._orientation_body.EvalPoseInWorld(context).GetAsMatrix34()
        return X[:, :3] @ self.spec.offset + X[:, 3]

    def points_from_plant(self, context) -> np.ndarray:
        """(k, 3) world positions of every operational point (all axes) [m]."""
        out = np.zeros((len(self._point_bodies), 3))
        for i, (body, offset) in enumerate(zip(self._point_bodies, self._offset_columns)):
            X = body.EvalPoseInWorld(context).GetAsMatrix34()
            out[i] = X[:, :3] @ offset[:, 0] + X[:, 3]
        return out

    def jacobian_from_plant(self, context) -> np.ndarray:
        """(r, n) J at the configuration in the plant ``context``, model column order."""
        plant, world, kV = self._info.plant, self._world, JacobianWrtVariable.kV
        if self.is_pose:
            J = plant.CalcJacobianSpatialVelocity(
                context, kV, self._point_frames[0], self._offset_columns[0][:, 0], world, world
            )
            return self._columns(np.vstack([J[3:], J[:3]]))
        blocks = []
        for frame, offset, rows in zip(self._point_frames, self._offset_columns, self.point_rows):
            J = plant.CalcJacobianTranslationalVelocity(context, kV, frame, offset, world, world)
            blocks.append(J if self._all_axes else J[rows])
        if self.has_orientation:
            J = plant.CalcJacobianSpatialVelocity(
                context, kV, self._orientation_body.body_frame(), np.zeros(3), world, world
            )
            blocks.append(J[:3][self.orientation_axes])
        return self._columns(np.vstack(blocks))

    def bias_from_plant(self, context) -> np.ndarray:
        """(r,) J̇q̇ at the state in the plant ``context`` (translational bias accelerations of the
        points, bias angular acceleration of the oriented frame)."""
        plant, world, kV = self._info.plant, self._world, JacobianWrtVariable.kV
        if self.is_pose:
            acc = plant.CalcBiasSpatialAcceleration(
                context, kV, self._point_frames[0], self._offset_columns[0][:, 0], world, world
            )
            return np.concatenate([acc.translational(), acc.rotational()])
        parts = []
        for frame, offset, rows in zip(self._point_frames, self._offset_columns, self.point_rows):
            acc = plant.CalcBiasTranslationalAcceleration(context, kV, frame, offset, world, world)[:, 0]
            parts.append(acc if self._all_axes else acc[rows])
        if self.has_orientation:
            acc = plant.CalcBiasSpatialAcceleration(
                context, kV, self._orientation_body.body_frame(), np.zeros(3), world, world
            )
            parts.append(acc.rotational()[self.orientation_axes])
        return np.concatenate(parts)
