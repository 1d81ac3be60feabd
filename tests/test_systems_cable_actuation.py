"""The cable force system: forces equal −Lᵀf + Aτ, energy is conserved, statics hold."""

import numpy as np
import pytest
from pydrake.multibody.tree import MultibodyForces
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

import drake_cable as dc
from drake_cable.model.loader import parse_spec
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.systems.cable_actuation import CableActuation
from drake_cable.systems.robot_plant import add_cable_robot
from tests.model_cases import random_states, two_body_model


def applied_generalized_force(robot, mode, q, a):
    """The generalized force (Drake order) the system applies, spatial forces included."""
    system = CableActuation(robot, force_mode=mode)
    ctx = system.CreateDefaultContext()
    x = np.concatenate([robot.info.to_drake_q(q), np.zeros(robot.plant.num_velocities())])
    system.GetInputPort("plant_state").FixValue(ctx, x)
    system.GetInputPort("actuation").FixValue(ctx, a)
    plant = robot.plant
    pctx = plant.CreateDefaultContext()
    plant.SetPositions(pctx, x[: plant.num_positions()])
    forces = MultibodyForces(plant)
    for esf in system.GetOutputPort("spatial_forces").Eval(ctx):
        body = plant.get_body(esf.body_index)
        R_WB = body.EvalPoseInWorld(pctx).rotation()
        body.AddInForce(pctx, R_WB @ esf.p_BoBq_B, esf.F_Bq_W, plant.world_frame(), forces)
    total = plant.CalcGeneralizedForces(pctx, forces)
    return total + system.GetOutputPort("generalized_forces").Eval(ctx)


@pytest.mark.parametrize("mode", ["spatial", "generalized"])
def test_applied_force_equals_minus_LT_f_plus_A_tau(robots, branching, mode):
    rng = np.random.default_rng(7)
    for robot in list(robots.values()) + [branching]:
        q = robot.q_initial + 0.1 * rng.uniform(-1, 1, robot.n)
        f = rng.uniform(-20, 60, robot.m)  # some negative: they must be clamped to zero
        tau = rng.uniform(-3, 3, robot.p)
        applied = applied_generalized_force(robot, mode, q, np.concatenate([f, tau]))
        expected = -robot.cable_jacobian(q).T @ np.maximum(f, 0.0) + robot.direct_actuation_matrix @ tau
        np.testing.assert_allclose(robot.info.from_drake_v(applied), expected, atol=1e-10, err_msg=robot.name)


@pytest.mark.parametrize("mode", ["spatial", "generalized"])
@pytest.mark.parametrize("jtype", ["spherical_fixed_xyz", "prismatic", "planar_yz", "universal_xz"])
def test_rotated_frames_and_arbitrary_axes_apply_minus_LT_f(mode, jtype):
    model = two_body_model(jtype, rotated=True)
    model["bodies"][1]["joint"]["actuated"] = True
    robot = dc.load_robot(parse_spec(model, f"{jtype}.yaml"))
    rng = np.random.default_rng(8)
    for q, _ in random_states(robot, seed=9, count=10):
        f = rng.uniform(-20, 60, robot.m)
        tau = rng.uniform(-3, 3, robot.p)
        applied = applied_generalized_force(robot, mode, q, np.concatenate([f, tau]))
        expected = -robot.cable_jacobian(q).T @ np.maximum(f, 0.0) + robot.direct_actuation_matrix @ tau
        np.testing.assert_allclose(robot.info.from_drake_v(applied), expected, atol=1e-10)


def test_non_finite_actuation_applies_nothing(robots):
    robot = robots["spiderarm"]
    a = np.full(robot.m + robot.p, np.nan)
    for mode in ("spatial", "generalized"):
        applied = applied_generalized_force(robot, mode, robot.q_initial, a)
        np.testing.assert_array_equal(applied, 0.0)


def simulator_with_constant_actuation(robot, a, time_step=0.0):
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, time_step=time_step)
    source = builder.AddSystem(ConstantVectorSource(a))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_ctx = systems.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    return diagram, simulator, systems.plant, plant_ctx


def test_zero_tensions_conserve_energy(robots, branching):
    rng = np.random.default_rng(8)
    for robot in list(robots.values()) + [branching]:
        _, sim, plant, pctx = simulator_with_constant_actuation(robot, np.zeros(robot.m + robot.p))
        plant.SetPositions(pctx, robot.info.to_drake_q(robot.q_initial))
        plant.SetVelocities(pctx, 0.5 * rng.standard_normal(robot.n))
        ApplySimulatorConfig(
            SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-10, max_step_size=0.01), sim
        )

        def energy():
            return plant.CalcKineticEnergy(pctx) + plant.CalcPotentialEnergy(pctx)

        e0 = energy()
        sim.AdvanceTo(2.0)
        assert abs(energy() - e0) < 1e-6 * abs(e0), robot.name
        assert plant.CalcKineticEnergy(pctx) > 1e-4  # it really moved


def test_minimum_norm_static_tensions_hold_the_robot_at_rest(robots):
    for robot in robots.values():
        a = minimum_norm_actuation(robot, robot.q_initial)
        assert a is not None, robot.name
        a_min, a_max = robot.actuation_bounds()
        assert np.all(a >= a_min - 1e-9) and np.all(a <= a_max + 1e-9)
        diagram, sim, plant, pctx = simulator_with_constant_actuation(robot, a)
        plant.SetPositions(pctx, robot.info.to_drake_q(robot.q_initial))
        derivatives = diagram.EvalTimeDerivatives(sim.get_context())
        vdot = derivatives.get_vector().CopyToVector()[plant.num_positions() : plant.num_multibody_states()]
        assert np.abs(vdot).max() < 1e-6, robot.name
        # and the unforced robot does accelerate (the test is not vacuous)
        diagram0, sim0, plant0, pctx0 = simulator_with_constant_actuation(robot, np.zeros_like(a))
        plant0.SetPositions(pctx0, robot.info.to_drake_q(robot.q_initial))
        vdot0 = diagram0.EvalTimeDerivatives(sim0.get_context()).get_vector().CopyToVector()
        assert np.abs(vdot0[plant0.num_positions() :]).max() > 1e-2


def test_discrete_plant_holds_statics_too(robots):
    robot = robots["spiderarm"]
    a = minimum_norm_actuation(robot, robot.q_initial)
    _, sim, plant, pctx = simulator_with_constant_actuation(robot, a, time_step=1e-3)
    plant.SetPositions(pctx, robot.q_initial)
    sim.AdvanceTo(1.0)
    np.testing.assert_allclose(plant.GetPositions(pctx), robot.q_initial, atol=1e-6)


def test_both_force_modes_give_the_same_closed_loop_run():
    from drake_cable.closed_loop import build_closed_loop
    from drake_cable.run_loop import simulate
    from drake_cable.scenario import load_scenario

    traces = {}
    for mode in ("spatial", "generalized"):
        scenario = load_scenario("fastkit_helix")  # hybrid, branching tree, moving platform
        scenario.duration = 0.5
        scenario.simulation.force_mode = mode
        traces[mode] = simulate(build_closed_loop(scenario)).trace
    assert np.abs(traces["generalized"]["x"] - traces["generalized"]["x"][0]).max() > 1e-3  # it moved
    np.testing.assert_allclose(traces["generalized"]["q"], traces["spatial"]["q"], atol=1e-9)
    np.testing.assert_allclose(traces["generalized"]["a"], traces["spatial"]["a"], atol=1e-6)


@pytest.mark.parametrize("mode", ["spatial", "generalized"])
def test_non_finite_cable_forces_are_a_clear_error(robots, mode):
    robot = robots["spiderarm"]
    system = CableActuation(robot, force_mode=mode)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("actuation").FixValue(ctx, np.full(robot.m + robot.p, 10.0))
    port = system.GetOutputPort("spatial_forces" if mode == "spatial" else "generalized_forces")
    x = np.concatenate([robot.info.to_drake_q(robot.q_initial), np.zeros(robot.n)])
    x[0] = np.nan
    system.GetInputPort("plant_state").FixValue(ctx, x)
    with pytest.raises(RuntimeError, match="the plant state is not finite"):
        port.Eval(ctx)


@pytest.mark.parametrize("mode", ["spatial", "generalized"])
def test_the_calc_passes_its_kernel_exactly_the_types_the_entry_point_was_compiled_for(robots, mode):
    """The output's calc calls the kernel's entry point without numba's type checks
    (:mod:`drake_cable.kernels.entry`), so the arrays it passes must have the compiled types: the
    inputs' ``Eval`` copies and the output's own vector, as a diagram hands them over."""
    from numba import typeof

    from drake_cable.kernels.actuation import applied_generalized_forces

    robot = robots["spiderarm"]
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, force_mode=mode)
    a = minimum_norm_actuation(robot, robot.q_initial)
    source = builder.AddSystem(ConstantVectorSource(a))
    builder.Connect(source.get_output_port(), systems.actuation.GetInputPort("actuation"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    cables = systems.actuation
    ctx = cables.GetMyContextFromRoot(context)
    (signature,) = [
        s
        for s in applied_generalized_forces.signatures
        if applied_generalized_forces.overloads[s].entry_point is cables._kernel
    ]
    x, act = cables.GetInputPort("plant_state").Eval(ctx), cables.GetInputPort("actuation").Eval(ctx)
    out = cables.GetOutputPort("generalized_forces").Allocate().get_mutable_value().get_mutable_value()
    passed = (cables._data, x if mode == "generalized" else cables._no_state, act, out)
    assert tuple(typeof(v) for v in passed) == tuple(signature)
    assert x.flags.owndata and act.flags.owndata  # Eval copies: nothing aliases the context
    expected = np.zeros(robot.plant.num_velocities())
    applied_generalized_forces(cables._data, passed[1], act, expected)
    np.testing.assert_array_equal(cables.GetOutputPort("generalized_forces").Eval(ctx), expected)


def test_only_the_joints_on_a_cable_path_are_computed_and_the_forces_do_not_change(robots, branching):
    """The force kernel skips the kinematics of joints that move no attachment (the SpiderArm's
    arm): the subset is parents-first and closed under parents, and the generalized force is
    bit for bit that of the whole tree (``cable_generalized_forces_at``)."""
    from drake_cable.kernels.cables import cable_generalized_forces_at
    from drake_cable.systems.cable_actuation import _path_order

    rng = np.random.default_rng(11)
    for robot in list(robots.values()) + [branching]:
        tree = robot.kinematic_tree
        tables = robot.cable_tables.kernel
        order = _path_order(tree.kernel_arguments[0], tables.path_joints)
        on_path = np.asarray(tables.group_on_path).any(axis=0)
        assert sorted(order) == list(np.flatnonzero(on_path))
        position = {k: i for i, k in enumerate(order)}
        for k in order:  # every ancestor is in the subset, before its child
            j = tree.parent[k]
            assert j < 0 or (j in position and position[j] < position[k])
        if robot is robots["spiderarm"]:
            assert len(order) == 6 < robot.n  # the cables move the base's joints only
        system = CableActuation(robot)
        for q, _ in random_states(robot, seed=int(rng.integers(1000)), count=4):
            f = rng.uniform(1.0, 50.0, robot.m)
            a = np.concatenate([f, np.zeros(robot.p)])
            x = np.concatenate([robot.info.to_drake_q(q), np.zeros(robot.plant.num_velocities())])
            out = np.zeros(robot.plant.num_velocities())
            assert system._kernel(system._data, x, a, out)
            whole = cable_generalized_forces_at(
                q,
                tree.kernel_arguments,
                tables.group_joint,
                tables.group_on_path,
                tables.geometry_arguments,
                f,
            )
            np.testing.assert_array_equal(robot.info.from_drake_v(out), whole)
