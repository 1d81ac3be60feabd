"""The tick kernel's hand-written products (the operational points R_j off + p_j, R_op =
R_jo R_o, the link segments' end points R_j x + p_j) against the numpy products they replaced,
≤ 1e-12 relative to the largest entry, at random states of the three paper robots."""

import numpy as np
import pytest
from numba import njit

from drake_cable.kernels.kinematics import angular_jacobian_and_bias, point_bias, point_jacobian
from drake_cable.kernels.rotations import rotation_to_rpy
from drake_cable.model.loader import parse_spec
from tests.loop_checks import assert_close
from tests.test_model_fixed_bodies import welded_model


@njit
def operational_terms_blas(st, out, v):
    """The reference: (x, J, J̇q̇, R_op, link segments) from the tick's joint kinematics in
    ``out`` with the points and rotations by @."""
    R, p, a, o = out.R, out.p, out.joint_axes, out.joint_points
    r, n = out.J.shape
    x, J, Jdot_v = np.zeros(r), np.zeros((r, n)), np.zeros(r)
    row = 0
    for k in range(st.op_joint.shape[0]):
        j = st.op_joint[k]
        point = R[j] @ st.op_offset[k] + p[j]
        Jt = point_jacobian(point, a, o, st.revolute, st.op_on_path[k])
        bias = point_bias(Jt, v, a, st.revolute, st.op_on_path[k], st.ancestor_or_self)
        while row < st.row_point.shape[0] and st.row_point[row] == k:
            ax = st.row_axis[row]
            x[row], J[row], Jdot_v[row] = point[ax], Jt[ax], bias[ax]
            row += 1
    R_op = np.eye(3)
    if st.angle_axes.shape[0] > 0:
        jo = st.orientation_joint
        R_op = R[jo] @ st.orientation_rotation if st.rotated else R[jo].copy()
        Jw, bias_w = angular_jacobian_and_bias(v, a, st.revolute, st.orientation_on_path, st.ancestor_or_self)
        angles = np.empty(3)
        rotation_to_rpy(R_op, angles)
        for i in range(st.angle_axes.shape[0]):
            ax = st.angle_axes[i]
            x[row + i], J[row + i], Jdot_v[row + i] = angles[ax], Jw[ax], bias_w[ax]
    links = np.zeros(out.link_segments.shape)
    for i in range(links.shape[0]):
        j = st.segment_joint[i]
        for e in range(2):
            links[i, e] = R[j] @ st.segment_local[i, e] + p[j]
    return x, J, Jdot_v, R_op, links


@njit
def is_rotated(st):
    return st.rotated


@pytest.fixture(scope="module")
def welded():
    """A pose space on a body welded to its host: R_op = R_host R_o (``rotated``)."""
    import drake_cable as dc

    return dc.load_robot(parse_spec(welded_model(), "welded.yaml"))


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar", "welded"])
def test_the_operational_terms_loops_equal_the_numpy_products(robots, welded, name):
    robot = welded if name == "welded" else robots[name]
    rng = np.random.default_rng(31)
    for _ in range(20):
        q = robot.q_initial + 0.3 * rng.uniform(-1, 1, robot.n)
        v = rng.uniform(-1, 1, robot.n)
        terms = robot.tick_terms(q, v)
        x, J, Jdot_v, R_op, links = operational_terms_blas(robot._tick_static, terms.buffers, v)
        assert_close(terms.x, x)
        assert_close(terms.J, J)
        assert_close(terms.Jdot_v, Jdot_v)
        if terms.R is not None:
            assert_close(terms.R, R_op)
        assert links.shape[0] > 0
        assert_close(terms.link_segments, links)
    assert is_rotated(robot._tick_static) == (name == "welded")
