"""Sensors (noisy cable lengths, encoders) and the forward-kinematics state estimator."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.systems.estimator import ForwardKinematicsEstimator
from drake_cable.systems.robot_plant import add_cable_robot
from drake_cable.systems.sensors import CableLengthSensor, JointEncoders, sample_noise


def drake_state(robot, q, v=None):
    v = np.zeros(robot.n) if v is None else v
    return np.concatenate([robot.info.to_drake_q(q), robot.info.to_drake_v(v)])


def sensor_output(system, port, x, t, context=None):
    ctx = system.CreateDefaultContext() if context is None else context
    ctx.SetTime(t)
    system.GetInputPort("plant_state").FixValue(ctx, x)
    return system.GetOutputPort(port).Eval(ctx).copy()


# ---------------------------------------------------------------------------------- sensors


def test_exact_lengths_with_zero_sigma(robots, branching):
    rng = np.random.default_rng(1)
    for robot in list(robots.values()) + [branching]:  # branching: Drake order ≠ model order
        sensor = CableLengthSensor(robot, sigma=0.0)
        q = robot.q_initial + 0.05 * rng.uniform(-1, 1, robot.n)
        out = sensor_output(sensor, "lengths", drake_state(robot, q), 0.37)
        np.testing.assert_allclose(out, robot.cable_lengths(q), rtol=0, atol=1e-14, err_msg=robot.name)


def test_length_noise_is_reproducible_and_white(robots):
    robot = robots["spiderarm"]
    x = drake_state(robot, robot.q_initial)
    exact = robot.cable_lengths(robot.q_initial)
    sigma, period = 1e-4, 0.01
    sensor = CableLengthSensor(robot, sigma=sigma, seed=4, period=period)
    ctx = sensor.CreateDefaultContext()
    a = sensor_output(sensor, "lengths", x, 0.5, ctx)
    # Same time: same output, however often evaluated, after other samples, in a new context,
    # and from a new sensor with the same seed.
    np.testing.assert_array_equal(sensor_output(sensor, "lengths", x, 0.5, ctx), a)
    sensor_output(sensor, "lengths", x, 0.2, ctx)
    np.testing.assert_array_equal(sensor_output(sensor, "lengths", x, 0.5, ctx), a)
    np.testing.assert_array_equal(sensor_output(sensor, "lengths", x, 0.5), a)
    np.testing.assert_array_equal(
        sensor_output(CableLengthSensor(robot, sigma=sigma, seed=4, period=period), "lengths", x, 0.5), a
    )
    np.testing.assert_allclose(a - exact, sample_noise(4, 50, sigma, robot.m), rtol=0, atol=1e-15)
    # Within a sample interval the noise is held; the next sample and another seed differ.
    np.testing.assert_array_equal(sensor_output(sensor, "lengths", x, 0.5 + 0.3 * period), a)
    assert np.all(sensor_output(sensor, "lengths", x, 0.5 + period) != a)
    other = CableLengthSensor(robot, sigma=sigma, seed=5, period=period)
    assert np.all(sensor_output(other, "lengths", x, 0.5) != a)
    # Statistics over 300 samples: zero mean, standard deviation σ, uncorrelated in time.
    noise = np.array([sensor_output(sensor, "lengths", x, k * period, ctx) - exact for k in range(300)])
    assert abs(noise.mean()) < 4 * sigma / np.sqrt(noise.size)
    assert noise.std() == pytest.approx(sigma, rel=0.1)
    lag1 = np.mean(noise[1:] * noise[:-1]) / sigma**2
    assert abs(lag1) < 0.15


def test_default_sample_period_is_one_millisecond(robots):
    robot = robots["bmarm"]
    sensor = CableLengthSensor(robot)  # σ = 1e-4, seed 0, period None
    x = drake_state(robot, robot.q_initial)
    noise = sensor_output(sensor, "lengths", x, 0.0123) - robot.cable_lengths(robot.q_initial)
    np.testing.assert_allclose(noise, sample_noise(0, 12, 1e-4, robot.m), rtol=0, atol=1e-15)
    with pytest.raises(ValueError):
        CableLengthSensor(robot, sigma=-1.0)


def test_length_sensor_is_direct_feedthrough_without_state(robots):
    robot = robots["bmarm"]
    sensor = CableLengthSensor(robot, sigma=0.0)
    assert sensor.num_discrete_state_groups() == 0
    assert sensor.HasDirectFeedthrough(0, 0)
    ctx = sensor.CreateDefaultContext()
    q2 = robot.q_initial + 0.05
    a = sensor_output(sensor, "lengths", drake_state(robot, robot.q_initial), 0.0, ctx)
    b = sensor_output(sensor, "lengths", drake_state(robot, q2), 0.0, ctx)  # no one-tick delay
    np.testing.assert_allclose(b, robot.cable_lengths(q2), atol=1e-14)
    assert np.all(a != b)


def test_encoders_report_the_actuated_coordinates(robots, branching):
    rng = np.random.default_rng(2)
    for robot in [robots["spiderarm"], robots["fastkit_planar"], branching]:
        q = robot.q_initial + 0.1 * rng.uniform(-1, 1, robot.n)
        x = drake_state(robot, q, rng.standard_normal(robot.n))
        enc = JointEncoders(robot)
        out = sensor_output(enc, "encoders", x, 0.1)
        np.testing.assert_array_equal(out, q[robot.actuated_coordinates], err_msg=robot.name)
        # noise: seeded like the length sensor
        noisy = JointEncoders(robot, sigma=1e-3, seed=7, period=0.01)
        np.testing.assert_allclose(
            sensor_output(noisy, "encoders", x, 0.1) - out, sample_noise(7, 10, 1e-3, robot.p), atol=1e-15
        )
        # quantisation to the resolution
        res = 1e-3
        quant = sensor_output(JointEncoders(robot, resolution=res), "encoders", x, 0.1)
        np.testing.assert_allclose(quant / res, np.round(quant / res), atol=1e-9)
        assert np.max(np.abs(quant - out)) <= res / 2 + 1e-15
        assert np.any(quant != out)
    assert JointEncoders(robots["bmarm"]).GetOutputPort("encoders").size() == 0


# ---------------------------------------------------------------------------------- estimator


class Probe(LeafSystem):
    """Reads the estimate and the true plant state in a periodic discrete update, like a
    controller updating at the estimator's rate, and records what it read."""

    def __init__(self, robot, period):
        super().__init__()
        self._robot = robot
        self._est = self.DeclareVectorInputPort("state_estimate", 2 * robot.n)
        self._diag = self.DeclareVectorInputPort("diagnostics", 3)
        nx = robot.plant.num_positions() + robot.plant.num_velocities()
        self._true = self.DeclareVectorInputPort("plant_state", nx)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.records = []

    def _update(self, context, discrete_state):
        robot = self._robot
        x = self._true.Eval(context)
        nq = robot.plant.num_positions()
        q = robot.info.from_drake_q(x[:nq])
        v = robot.info.from_drake_v(x[nq:])
        est = self._est.Eval(context)
        self.records.append(
            (context.get_time(), est.copy(), q.copy(), v.copy(), self._diag.Eval(context).copy())
        )


def build(robot, actuation, period, sigma=0.0, tau=0.0, seed=0):
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot)
    source = builder.AddSystem(ConstantVectorSource(actuation))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    state = systems.plant.get_state_output_port()
    sensor = builder.AddSystem(CableLengthSensor(robot, sigma=sigma, seed=seed, period=period))
    estimator = builder.AddSystem(
        ForwardKinematicsEstimator(robot, period, q_initial=robot.q_initial, velocity_filter_tau=tau)
    )
    probe = builder.AddSystem(Probe(robot, period))
    builder.Connect(state, sensor.GetInputPort("plant_state"))
    builder.Connect(sensor.GetOutputPort("lengths"), estimator.GetInputPort("lengths"))
    if robot.p:
        encoders = builder.AddSystem(JointEncoders(robot))
        builder.Connect(state, encoders.GetInputPort("plant_state"))
        builder.Connect(encoders.GetOutputPort("encoders"), estimator.GetInputPort("encoders"))
    builder.Connect(estimator.GetOutputPort("state_estimate"), probe.GetInputPort("state_estimate"))
    builder.Connect(estimator.GetOutputPort("diagnostics"), probe.GetInputPort("diagnostics"))
    builder.Connect(state, probe.GetInputPort("plant_state"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_ctx = systems.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    systems.plant.SetPositions(plant_ctx, robot.info.to_drake_q(robot.q_initial))
    return simulator, estimator, probe


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_estimator_at_rest_reports_q_initial(robots, name):
    robot = robots[name]
    a = minimum_norm_actuation(robot, robot.q_initial)
    assert a is not None
    simulator, estimator, probe = build(robot, a, period=0.01)
    assert estimator.num_input_ports() == (2 if robot.p else 1)  # no encoder port for BMArm
    simulator.AdvanceTo(0.1)
    assert len(probe.records) == 10
    for t, est, q, v, diag in probe.records:
        np.testing.assert_allclose(
            est[: robot.n], robot.q_initial, atol=1e-9, rtol=0, err_msg=f"{name} t={t}"
        )
        np.testing.assert_allclose(est[robot.n :], 0.0, atol=1e-9, err_msg=f"{name} t={t}")
        assert diag[2] == 1.0 and diag[0] < 1e-9
        # the plant really is at rest, so the estimate is also the true state
        assert np.max(np.abs(q - robot.q_initial)) < 1e-9 and np.max(np.abs(v)) < 1e-9


def test_estimator_tracks_a_moving_robot_without_delay(robots):
    """Under a non-static constant actuation the robot moves; a controller reading the
    estimate at the sample time t_k must get q(t_k) (no one-tick delay) and the backward
    difference (q_k − q_{k−1})/Δt = q̇(t_k − Δt/2) + O(Δt²), i.e. q̇(t_k) to within
    about Δt/2·|q̈|."""
    robot = robots["spiderarm"]
    a = minimum_norm_actuation(robot, robot.q_initial)
    a[: robot.m] *= 0.9  # the platform sags
    a[robot.m + 4] += 0.5  # and a wrist joint turns (velocity from the encoders)
    period = 0.005
    simulator, estimator, probe = build(robot, a, period)
    simulator.AdvanceTo(0.1)
    records = probe.records
    assert len(records) == 20
    t0, est0, *_ = records[0]
    assert t0 == 0.0
    np.testing.assert_array_equal(est0[robot.n :], 0.0)  # first sample: q̇ = 0
    n = robot.n
    moved = False
    for k in range(1, len(records)):
        t, est, q, v, diag = records[k]
        assert diag[2] == 1.0
        np.testing.assert_allclose(est[:n], q, atol=1e-9, rtol=0)  # the state at t_k, not t_{k−1}
        if k < 3:
            continue
        acc = (v - records[k - 1][3]) / period
        bound = period * np.max(np.abs(acc)) + 1e-6
        err = np.abs(est[n:] - v)
        assert np.max(err) < bound, (t, err, bound)
        # and the plain difference is really used: it equals (q_k − q_{k−1})/Δt
        np.testing.assert_allclose(est[n:], (est[:n] - records[k - 1][1][:n]) / period, atol=1e-9)
        moved = moved or np.max(np.abs(v)) > 10 * bound
    assert moved  # the check above is meaningful: the velocity is much larger than the bound
    assert np.max(np.abs(records[-1][3][6:])) > 1e-3  # the arm moves too


def test_estimator_costs_one_solve_per_step(robots):
    robot = robots["bmarm"]
    est = ForwardKinematicsEstimator(robot, 0.01, q_initial=robot.q_initial)
    ctx = est.CreateDefaultContext()
    est.GetInputPort("lengths").FixValue(ctx, robot.cable_lengths(robot.q_initial + 0.01))
    count = est.solve_count
    x = est.GetOutputPort("state_estimate").Eval(ctx).copy()
    d = est.GetOutputPort("diagnostics").Eval(ctx).copy()
    est.GetOutputPort("state_estimate").Eval(ctx)
    assert est.solve_count == count + 1
    np.testing.assert_allclose(x[:4], robot.q_initial + 0.01, atol=1e-9)
    np.testing.assert_array_equal(x[4:], 0.0)  # t = 0: first sample
    assert d[2] == 1.0
    # The periodic update stores exactly the value that was read, without another solve.
    state = est.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert est.solve_count == count + 1
    np.testing.assert_array_equal(state.get_vector(0).CopyToVector(), np.concatenate([x, [0.0]]))
    # a new time invalidates the cache
    ctx.SetTime(0.01)
    est.GetOutputPort("diagnostics").Eval(ctx)
    assert est.solve_count == count + 2


def test_estimator_reports_fk_failure(robots):
    robot = robots["spiderarm"]
    est = ForwardKinematicsEstimator(robot, 0.01, q_initial=robot.q_initial)
    ctx = est.CreateDefaultContext()
    est.GetInputPort("lengths").FixValue(ctx, np.full(robot.m, np.nan))
    est.GetInputPort("encoders").FixValue(ctx, robot.q_initial[robot.actuated_coordinates])
    x = est.GetOutputPort("state_estimate").Eval(ctx)
    d = est.GetOutputPort("diagnostics").Eval(ctx)
    assert d[2] == 0.0
    np.testing.assert_array_equal(x[: robot.n], robot.q_initial)  # best estimate: the warm start
    # NaN encoders cannot poison the estimate either
    est.GetInputPort("lengths").FixValue(ctx, robot.cable_lengths(robot.q_initial))
    est.GetInputPort("encoders").FixValue(ctx, np.full(robot.p, np.nan))
    x = est.GetOutputPort("state_estimate").Eval(ctx)
    assert np.all(np.isfinite(x))
    assert est.GetOutputPort("diagnostics").Eval(ctx)[2] == 0.0


def test_velocity_filter_reduces_noise(robots):
    """At rest with σ = 0.1 mm, a first-order filter with τ = 5Δt must cut the velocity
    noise of the plain difference substantially (to roughly √(α/(2−α)) ≈ 0.3 of it,
    α = Δt/(τ+Δt), less since differenced noise is negatively correlated)."""
    robot = robots["bmarm"]
    a = minimum_norm_actuation(robot, robot.q_initial)
    period = 0.01
    stds = []
    for tau in (0.0, 5 * period):
        simulator, _, probe = build(robot, a, period, sigma=1e-4, tau=tau, seed=3)
        simulator.AdvanceTo(0.6)
        v_est = np.array([r[1][robot.n :] for r in probe.records[10:]])
        stds.append(v_est.std())
    assert stds[0] > 0.1  # the noise is really there (√2·σ‖L_u⁺‖_F/(√|u|·Δt) ≈ 0.4 rad/s)
    assert stds[1] < 0.5 * stds[0]
