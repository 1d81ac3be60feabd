"""Reference trajectories: analytic derivatives, rest-to-rest ends, way points, poses, errors, source."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from drake_cable import trajectories as tr
from drake_cable.errors import TrajectoryError
from drake_cable.systems.reference_source import TrajectorySource
from drake_cable.trajectories import (
    CylinderSineWave,
    Hold,
    OrientationPath,
    PathTrajectory,
    PoseTrajectory,
    QuinticWaypoints,
    Rose,
    SphericalHelix,
    Toroidal,
    parse_plane,
    quintic_time_scaling,
    rectangular_trajectory,
    rotation_to_rpy,
    rpy_to_rotation,
    star_trajectory,
)

START = np.array([0.0, 0.59527, 0.00089])
H = 1e-5  # finite-difference step [s]

TRAJECTORIES = {
    "rose": lambda: PathTrajectory(Rose(), START, 8.0),
    "rose_odd": lambda: PathTrajectory(Rose(amplitude=0.2, petals=3, plane="zx"), START, 6.0),
    "cylinder_sine_wave": lambda: PathTrajectory(CylinderSineWave(), START, 10.0),
    "spherical_helix": lambda: PathTrajectory(SphericalHelix(plane="yz"), START, 10.0),
    "helix_tilted": lambda: PathTrajectory(SphericalHelix(plane=[[1, 0, -0.2], [0.3, 1, 0]]), START, 10.0),
    "toroidal": lambda: PathTrajectory(Toroidal(), START, 12.0),
    "star": lambda: star_trajectory(START),
    "rectangle": lambda: rectangular_trajectory(START, 0.1, 0.05, 3.0, plane="yx"),
    "waypoints": lambda: QuinticWaypoints([START, START + [0.1, 0, 0], START + [0.1, -0.2, 0.3]], [1.0, 2.5]),
}
CLOSED = ("rose", "rose_odd", "cylinder_sine_wave", "toroidal", "star", "rectangle")


def central_difference(f, t, h=H):
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)


def random_times(traj, n=20, seed=0):
    return np.random.default_rng(seed).uniform(0.0, traj.duration, n)


def test_quintic_time_scaling_values_and_derivatives():
    T = 2.0
    assert quintic_time_scaling(0.0, T) == (0.0, 0.0, 0.0)
    assert quintic_time_scaling(-1.0, T) == (0.0, 0.0, 0.0)
    assert quintic_time_scaling(T, T) == (1.0, 0.0, 0.0)
    assert quintic_time_scaling(5.0, T) == (1.0, 0.0, 0.0)
    s, ds, dds = quintic_time_scaling(1.0, T)
    assert (
        s == pytest.approx(0.5) and ds == pytest.approx(30 / 16 / T) and dds == pytest.approx(0.0, abs=1e-12)
    )
    for t in np.random.default_rng(0).uniform(0.0, T, 20):
        s, ds, dds = quintic_time_scaling(t, T)
        # scales: max ṡ = 15/(8T), max |s̈| = 10/(√3 T²)
        assert ds == pytest.approx(central_difference(lambda x: quintic_time_scaling(x, T)[0], t), abs=1e-8)
        assert dds == pytest.approx(central_difference(lambda x: quintic_time_scaling(x, T)[1], t), abs=1e-8)


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_derivatives_match_finite_differences(name):
    traj = TRAJECTORIES[name]()
    times = random_times(traj)
    _, xd, xdd = traj.sample(times)
    v_scale, a_scale = np.abs(xd).max(), np.abs(xdd).max()
    assert v_scale > 0 and a_scale > 0
    for t, v, a in zip(times, xd, xdd):
        np.testing.assert_allclose(
            v, central_difference(lambda s: traj.evaluate(s)[0], t), atol=1e-6 * v_scale
        )
        np.testing.assert_allclose(
            a, central_difference(lambda s: traj.evaluate(s)[1], t), atol=1e-6 * a_scale
        )


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_starts_at_start_at_rest_and_ends_at_rest(name):
    traj = TRAJECTORIES[name]()
    assert traj.dimension == 3 and not traj.is_pose
    for t in (-1.0, 0.0):
        x, xd, xdd = traj.evaluate(t)
        np.testing.assert_array_equal(x, START)
        np.testing.assert_array_equal(xd, 0.0)
        np.testing.assert_array_equal(xdd, 0.0)
    x_end = traj.evaluate(traj.duration)[0]
    for t in (traj.duration, traj.duration + 2.0):
        x, xd, xdd = traj.evaluate(t)
        np.testing.assert_array_equal(x, x_end)
        np.testing.assert_array_equal(xd, 0.0)
        np.testing.assert_array_equal(xdd, 0.0)
    # just inside the ends the motion is still close to rest (no jump at the clamp)
    for t in (1e-4, traj.duration - 1e-4):
        _, xd, xdd = traj.evaluate(t)
        assert np.abs(xd).max() < 1e-4 and np.abs(xdd).max() < 1e-1
    if name in CLOSED:
        np.testing.assert_allclose(x_end, START, atol=1e-12)


def test_a_plane_given_by_two_vectors_is_made_orthonormal():
    u, w, n = parse_plane([[2.0, 0.0, 0.0], [1.0, 0.0, 3.0]])  # w made orthogonal to u
    np.testing.assert_allclose([u, w, n], [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-15)
    u, w, n = parse_plane([[1, 0, -0.2], [0.3, 1, 0]])
    np.testing.assert_allclose([u @ u, w @ w, u @ w], [1, 1, 0], atol=1e-15)
    np.testing.assert_allclose(n, np.cross(u, w), atol=1e-15)
    # the axis planes given as vectors are the strings' planes, bit for bit
    for text, vectors in (("xz", [[1, 0, 0], [0, 0, 1]]), ("yx", [[0, 1, 0], [1, 0, 0]])):
        assert all(np.array_equal(a, b) for a, b in zip(parse_plane(text), parse_plane(vectors)))
        a = PathTrajectory(SphericalHelix(plane=text), START, 4.0)
        b = PathTrajectory(SphericalHelix(plane=vectors), START, 4.0)
        assert all(np.array_equal(x, y) for x, y in zip(a.evaluate(1.3), b.evaluate(1.3)))
    for bad in (
        [[1, 0, 0], [2, 0, 0]],
        [[0, 0, 0], [0, 1, 0]],
        [[1, 0], [0, 1]],
        [[1, 0, np.nan], [0, 1, 0]],
    ):
        with pytest.raises(TrajectoryError, match="plane must be"):
            parse_plane(bad)


def test_a_helix_in_a_tilted_plane_lies_on_its_sphere():
    u, w, n = parse_plane([[1, 0, -0.2], [0.3, 1, 0]])
    helix = PathTrajectory(
        SphericalHelix(radius=0.1, height=0.2, turns=3, plane=[[1, 0, -0.2], [0.3, 1, 0]]), START, 5.0
    )
    centre = START + 0.1 * n  # from its bottom pole up along n = u × w
    for t in np.linspace(0.0, 5.0, 23):
        assert np.linalg.norm(helix.evaluate(t)[0] - centre) == pytest.approx(0.1, abs=1e-12)
    np.testing.assert_allclose(helix.evaluate(5.0)[0], START + 0.2 * n, atol=1e-12)  # the top pole


def test_paths_start_at_zero_offset_and_follow_their_formula():
    u, w, n = parse_plane("xz")
    np.testing.assert_array_equal(n, [0, -1, 0])
    sigma = 0.3
    phi = 2 * math.pi * sigma
    expect = {
        Rose(0.45, 2, "xz"): 0.45 * math.sin(2 * phi) * (math.cos(phi) * u + math.sin(phi) * w),
        CylinderSineWave(0.2, 0.05, 4, "xz"): 0.2 * (math.cos(phi) - 1) * u
        + 0.2 * math.sin(phi) * w
        + 0.05 * math.sin(4 * phi) * n,
        SphericalHelix(0.1, 0.2, 4, "xz"): 0.1
        * math.sin(math.pi * sigma)
        * (math.cos(4 * phi) * u + math.sin(4 * phi) * w)
        + 0.1 * (1 - math.cos(math.pi * sigma)) * n,
        Toroidal(0.05, 0.015, 8, "xz"): (0.05 + 0.015 * math.cos(8 * phi))
        * (math.cos(phi) * u + math.sin(phi) * w)
        - 0.065 * u
        + 0.015 * math.sin(8 * phi) * n,
    }
    for path, c in expect.items():
        np.testing.assert_array_equal(path.offset(0.0)[0], 0.0)
        np.testing.assert_allclose(path.offset(sigma)[0], c, atol=1e-15, err_msg=type(path).__name__)
    np.testing.assert_allclose(SphericalHelix().offset(1.0)[0], [0, 0, 0.2], atol=1e-15)  # top pole


def test_waypoints_pass_through_every_way_point_at_its_time():
    points = START + np.array([[0, 0, 0], [0.1, 0, 0], [0.1, -0.2, 0.3], [0, 0.05, 0.3]])
    traj = QuinticWaypoints(points, [1.0, 2.5, 0.7])
    np.testing.assert_allclose(traj.times, [0.0, 1.0, 3.5, 4.2])
    assert traj.duration == pytest.approx(4.2)
    for t, p in zip(traj.times, points):
        x, xd, xdd = traj.evaluate(t)
        np.testing.assert_allclose(x, p, atol=1e-15)
        np.testing.assert_allclose(xd, 0.0, atol=1e-15)
        np.testing.assert_allclose(xdd, 0.0, atol=1e-12)
    # half-way along a segment, every coordinate is half-way (each coordinate independently)
    np.testing.assert_allclose(traj.evaluate(2.25)[0], 0.5 * (points[1] + points[2]), atol=1e-15)


def test_bmarm_star():
    star = star_trajectory(START)
    assert star.duration == pytest.approx(5.0)
    np.testing.assert_allclose(star.times, [0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.0])
    np.testing.assert_allclose(star.evaluate(0.5)[0], START + [0.075, 0, 0], atol=1e-15)
    np.testing.assert_allclose(star.evaluate(1.5)[0], START + [-0.046, 0, -0.088], atol=1e-15)
    np.testing.assert_allclose(star.evaluate(2.5)[0], START + [0, 0, 0.054], atol=1e-15)
    # the star stays in the plane y = start y
    np.testing.assert_array_equal(star.sample(np.linspace(0, 5, 41))[0][:, 1], START[1])
    big = star_trajectory(START, scale=2.0)
    np.testing.assert_allclose(big.evaluate(0.5)[0], START + [0.15, 0, 0], atol=1e-15)


def test_rectangle_corners_and_durations():
    rect = rectangular_trajectory(START, 0.3, 0.1, 4.0, plane="xy")
    np.testing.assert_allclose(rect.segment_durations, [1.5, 0.5, 1.5, 0.5])
    corners = START + np.array([[0, 0, 0], [0.3, 0, 0], [0.3, 0.1, 0], [0, 0.1, 0], [0, 0, 0]])
    for t, p in zip(rect.times, corners):
        np.testing.assert_allclose(rect.evaluate(t)[0], p, atol=1e-15)


def test_hold_is_constant():
    for point in (START, np.r_[START, 0.1, -0.2, 0.3]):
        hold = Hold(point, 2.0)
        assert hold.dimension == len(point) and hold.is_pose == (len(point) == 6)
        X, Xd, Xdd = hold.sample([-1.0, 0.0, 0.7, 2.0, 3.0])
        np.testing.assert_array_equal(X, np.tile(point, (5, 1)))
        np.testing.assert_array_equal(Xd, 0.0)
        np.testing.assert_array_equal(Xdd, 0.0)


def test_sample_shapes():
    traj = TRAJECTORIES["rose"]()
    X, Xd, Xdd = traj.sample(np.linspace(0, traj.duration, 7))
    assert X.shape == Xd.shape == Xdd.shape == (7, 3)
    np.testing.assert_array_equal(X[3], traj.evaluate(traj.duration / 2)[0])


# --------------------------------------------------------------------------- orientation


def vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


R0 = rpy_to_rotation([0.3, -0.4, 1.1])


def pose_trajectory(amplitude=0.5, axis=(1.0, 2.0, -0.5), cycles=1.5):
    return PoseTrajectory(PathTrajectory(Rose(), START, 8.0), OrientationPath(R0, axis, amplitude, cycles))


def test_rpy_round_trip_and_drake_convention():
    rng = np.random.default_rng(3)
    for _ in range(20):
        rpy = rng.uniform([-math.pi, -math.pi / 2 + 0.01, -math.pi], [math.pi, math.pi / 2 - 0.01, math.pi])
        R = rpy_to_rotation(rpy)
        np.testing.assert_allclose(R, RollPitchYaw(rpy).ToRotationMatrix().matrix(), atol=1e-14)
        np.testing.assert_allclose(rotation_to_rpy(R), rpy, atol=1e-9)
    # gimbal lock: yaw folded into roll
    for pitch in (math.pi / 2, -math.pi / 2):
        R = rpy_to_rotation([0.7, pitch, 0.0])
        np.testing.assert_allclose(rotation_to_rpy(R), [0.7, pitch, 0.0], atol=1e-9)
        R = rpy_to_rotation([0.2, pitch, 0.5])
        np.testing.assert_allclose(rpy_to_rotation(rotation_to_rpy(R)), R, atol=1e-9)
        assert rotation_to_rpy(R)[2] == 0.0


def test_pose_angular_velocity_and_acceleration_match_finite_differences():
    traj = pose_trajectory()
    assert traj.dimension == 6 and traj.is_pose and traj.duration == 8.0

    def R_at(t):
        return rpy_to_rotation(traj.evaluate(t)[0][3:])

    times = random_times(traj, seed=1)
    _, xd, xdd = traj.sample(times)
    w_scale, a_scale = np.abs(xd[:, 3:]).max(), np.abs(xdd[:, 3:]).max()
    assert w_scale > 0.1 and a_scale > 0.1
    for t, v, a in zip(times, xd, xdd):
        omega_fd = vee(central_difference(R_at, t) @ R_at(t).T)
        np.testing.assert_allclose(v[3:], omega_fd, atol=1e-6 * w_scale)
        np.testing.assert_allclose(
            a[3:], central_difference(lambda s: traj.evaluate(s)[1][3:], t), atol=1e-6 * a_scale
        )
        np.testing.assert_array_equal(v[:3], traj.position.evaluate(t)[1])
    # the rotation axis is the normalised world axis
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    np.testing.assert_allclose(np.cross(xd[5, 3:], axis), 0.0, atol=1e-12)


def test_pose_starts_at_R0_at_rest_and_ends_at_rest():
    traj = pose_trajectory()
    x, xd, xdd = traj.evaluate(0.0)
    np.testing.assert_array_equal(x[:3], START)
    np.testing.assert_allclose(rpy_to_rotation(x[3:]), R0, atol=1e-14)
    np.testing.assert_array_equal(xd, 0.0)
    np.testing.assert_array_equal(xdd, 0.0)
    x, xd, xdd = traj.evaluate(traj.duration + 1.0)
    np.testing.assert_array_equal(xd, 0.0)
    np.testing.assert_array_equal(xdd, 0.0)
    # φ(1) = A sin(2π·1.5) = 0: back at R0
    np.testing.assert_allclose(rpy_to_rotation(x[3:]), R0, atol=1e-12)


def test_zero_amplitude_orientation_is_constant():
    traj = pose_trajectory(amplitude=0.0)
    X, Xd, Xdd = traj.sample(np.linspace(-1, 9, 23))
    np.testing.assert_allclose(X[:, 3:], np.tile(rotation_to_rpy(R0), (23, 1)), atol=1e-15)
    np.testing.assert_array_equal(Xd[:, 3:], 0.0)
    np.testing.assert_array_equal(Xdd[:, 3:], 0.0)


# --------------------------------------------------------------------------- errors


BAD_INPUT = {
    "duration": lambda: PathTrajectory(Rose(), START, 0.0),
    "duration ": lambda: PathTrajectory(Rose(), START, -1.0),
    "duration  ": lambda: Hold(START, 0.0),
    "start": lambda: PathTrajectory(Rose(), [0.0, 1.0], 1.0),
    "start ": lambda: PathTrajectory(Rose(), [0.0, np.nan, 0.0], 1.0),
    "start  ": lambda: star_trajectory([np.nan, 0.0, 0.0]),
    "points": lambda: QuinticWaypoints([[0.0, 0.0], [1.0, 1.0]], [1.0]),
    "points ": lambda: QuinticWaypoints([[0.0, 0.0, 0.0]], []),
    "point": lambda: Hold([0.0, 0.0, 0.0, 1.0], 1.0),
    "segment_durations": lambda: QuinticWaypoints([START, START + 0.1], [1.0, 1.0]),
    "segment_durations ": lambda: QuinticWaypoints([START, START + 0.1], [0.0]),
    "segment_durations  ": lambda: star_trajectory(START, vertices=[(0, 0), (0.1, 0)]),
    "plane": lambda: Rose(plane="xx"),
    "plane ": lambda: CylinderSineWave(plane="xw"),
    "plane  ": lambda: star_trajectory(START, plane="xyz"),
    "vertices": lambda: star_trajectory(START, vertices=[(0.1, 0), (0, 0)], segment_durations=[1.0]),
    "scale": lambda: star_trajectory(START, scale=0.0),
    "width": lambda: rectangular_trajectory(START, 0.0, 0.1, 1.0),
    "height": lambda: rectangular_trajectory(START, 0.1, np.nan, 1.0),
    "amplitude": lambda: Rose(amplitude=-0.1),
    "petals": lambda: Rose(petals=2.5),
    "radius": lambda: SphericalHelix(radius=0.0),
    "windings": lambda: Toroidal(windings=0),
    "axis": lambda: OrientationPath(np.eye(3), axis=(0, 0, 0)),
    "axis ": lambda: OrientationPath(np.eye(3), axis=(0, 1)),
    "R0": lambda: OrientationPath(2 * np.eye(3)),
    "R0 ": lambda: OrientationPath(-np.eye(3)),
    "cycles": lambda: OrientationPath(np.eye(3), cycles=0.0),
    "position": lambda: PoseTrajectory(Hold(np.zeros(6), 1.0), OrientationPath(np.eye(3))),
    "t": lambda: Hold(START, 1.0).evaluate(np.nan),
}


@pytest.mark.parametrize("parameter", BAD_INPUT)
def test_bad_input_raises_trajectory_error_naming_the_parameter(parameter):
    with pytest.raises(TrajectoryError, match=rf"^{parameter.strip()}\b"):
        BAD_INPUT[parameter]()


# --------------------------------------------------------------------------- Drake system


@pytest.mark.parametrize("make", [lambda: star_trajectory(START), pose_trajectory])
def test_trajectory_source_outputs_the_reference(make):
    traj = make()
    source = TrajectorySource(traj)
    port = source.GetOutputPort("reference")
    assert port.size() == 3 * traj.dimension
    context = source.CreateDefaultContext()
    for t in (0.0, 1.3, 2.7, 100.0):
        context.SetTime(t)
        np.testing.assert_array_equal(port.Eval(context), np.concatenate(traj.evaluate(t)))


def _fd(traj, t, h=1e-6):
    return (traj.evaluate(t + h)[0] - traj.evaluate(t - h)[0]) / (2 * h)


def test_operational_trajectory_picks_the_simple_forms():
    path = tr.PathTrajectory(tr.Rose(amplitude=0.2), [0.1, 0.2, 0.3], 4.0)
    start = np.array([[0.1, 0.2, 0.3]])
    assert tr.operational_trajectory(path, start, [[0, 1, 2]]) is path
    axes = tr.operational_trajectory(path, start, [[0, 2]])
    assert isinstance(axes, tr.AxesTrajectory) and axes.dimension == 2
    orientation = tr.OrientationPath(np.eye(3), [0, 0, 1], 0.3, 1.0)
    assert isinstance(
        tr.operational_trajectory(path, start, [[0, 1, 2]], orientation, [0, 1, 2]), tr.PoseTrajectory
    )


def test_stacked_points_follow_one_path_from_their_own_starts():
    path = tr.PathTrajectory(tr.Rose(amplitude=0.2), [0.1, 0.2, 0.3], 4.0)
    starts = np.array([[0.1, 0.2, 0.3], [1.0, 0.0, 0.0], [0.0, -1.0, 2.0]])
    traj = tr.operational_trajectory(path, starts, [[0, 1, 2], [0, 1], [2]])
    assert isinstance(traj, tr.StackedTrajectory) and traj.dimension == 6
    for t in (0.0, 0.7, 2.1, 4.0):
        p = path.evaluate(t)[0]
        x, xd, _ = traj.evaluate(t)
        np.testing.assert_allclose(
            x,
            np.concatenate([p, (starts[1] + p - starts[0])[:2], (starts[2] + p - starts[0])[2:]]),
            atol=1e-15,
        )
    np.testing.assert_allclose(traj.evaluate(1.3)[1], _fd(traj, 1.3), atol=1e-7)


def test_angle_rows_follow_the_orientation_path_with_world_angular_velocity():
    path = tr.PathTrajectory(tr.Rose(amplitude=0.2), [0.0, 0.0, 0.0], 4.0)
    R0 = tr.rpy_to_rotation([0.1, -0.2, 0.3])
    orientation = tr.OrientationPath(R0, [0.3, -0.5, 1.0], 0.4, 1.0)
    only = tr.operational_trajectory(path, np.zeros((0, 3)), [], orientation, [0, 1, 2])
    subset = tr.operational_trajectory(path, np.zeros((1, 3)), [[0]], orientation, [2])
    assert (only.dimension, subset.dimension) == (3, 2)
    pose = tr.PoseTrajectory(path, orientation)
    for t in (0.0, 1.1, 2.9):
        x, xd, xdd = pose.evaluate(t)
        for got, want in zip(only.evaluate(t), (x[3:], xd[3:], xdd[3:])):
            np.testing.assert_allclose(got, want, atol=1e-15)
        for got, want in zip(subset.evaluate(t), (x[[0, 5]], xd[[0, 5]], xdd[[0, 5]])):
            np.testing.assert_allclose(got, want, atol=1e-15)


@pytest.mark.parametrize("make", [lambda: star_trajectory(START), pose_trajectory])
def test_the_sampled_reference_is_the_sources_value_at_every_tick(make):
    """The closed loop's C++ source of the samples at k·T gives, at each tick, exactly what
    ``TrajectorySource`` gives there (bit for bit), and holds it between ticks."""
    from drake_cable.systems.reference_source import sampled_reference

    traj = make()
    period, ticks = 0.01, 250
    sampled, exact = sampled_reference(traj, period, ticks), TrajectorySource(traj)
    s_ctx, e_ctx = sampled.CreateDefaultContext(), exact.CreateDefaultContext()
    for k in range(ticks + 1):
        s_ctx.SetTime(k * period)
        e_ctx.SetTime(k * period)
        assert np.array_equal(
            sampled.get_output_port().Eval(s_ctx), exact.GetOutputPort("reference").Eval(e_ctx)
        )
    s_ctx.SetTime(3.5 * period)
    e_ctx.SetTime(3 * period)
    assert np.array_equal(sampled.get_output_port().Eval(s_ctx), exact.GetOutputPort("reference").Eval(e_ctx))
    with pytest.raises(TrajectoryError):
        sampled_reference("not a trajectory", period, ticks)
