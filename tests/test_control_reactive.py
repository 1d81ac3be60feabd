"""One reactive tick: EoM and bounds hold, the QP backends agree, failures are statuses."""

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.config.controller import (
    ControllerSettings,
    InterferenceSettings,
    JointLimitSettings,
    ManipulabilitySettings,
)
from drake_cable.config.scenario import theta_vector
from drake_cable.control.diagnostics import INFEASIBLE, NONFINITE, OK, ControllerDiagnostics
from drake_cable.control.reactive import ReactiveLaw
from drake_cable.control.tracking import tracking_error
from drake_cable.model.loader import parse_spec
from tests.model_cases import OPERATIONAL_SPACES, two_body_model

UR3_LINKS = ["shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"]


def settings_for(name, solver="daqp"):
    if name == "bmarm":
        return ControllerSettings(
            kp=[200], kd=[28], solver=solver, joint_limits=JointLimitSettings(enabled=True)
        )
    if name == "spiderarm":
        return ControllerSettings(
            kp=[40, 40, 40, 5, 5, 5],
            kd=[12.6, 12.6, 12.6, 4.5, 4.5, 4.5],
            solver=solver,
            interference=InterferenceSettings(
                enabled=True, cable_bodies=UR3_LINKS, hard_limit=0.1, hard_band=0.5
            ),
        )
    return ControllerSettings(
        rate_hz=200,
        kp=[200],
        kd=[20],
        solver=solver,
        interference=InterferenceSettings(
            enabled=True, body_pairs=[["platform", "base_1"], ["platform", "base_2"]]
        ),
    )


def random_tick(robot, rng):
    q = robot.q_initial + 0.03 * rng.uniform(-1, 1, robot.n)
    v = 0.05 * rng.uniform(-1, 1, robot.n)
    x0 = robot.operational_coordinates(q)
    offset = np.zeros(robot.r)
    offset[:3] = 0.01 * rng.uniform(-1, 1, 3)
    ref = np.concatenate([x0 + offset, 0.05 * rng.uniform(-1, 1, robot.r), 0.1 * rng.uniform(-1, 1, robot.r)])
    return q, v, ref


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_solution_satisfies_eom_and_bounds(robots, name):
    robot = robots[name]
    law = ReactiveLaw(robot, settings_for(name))
    rng = np.random.default_rng(10)
    a_min, a_max = robot.actuation_bounds()
    hard_ticks = 0
    for _ in range(10):
        q, v, ref = random_tick(robot, rng)
        res = law.step(q, v, ref, theta_vector(rng.uniform(-1, 1, robot.n), 1e-6, 0.1))
        assert res.status == OK, res.reason
        t = robot.tick_terms(q, v)
        residual = t.M @ res.qdd + t.C + t.G - t.B @ res.a
        assert np.abs(residual).max() < 1e-6
        assert np.all(res.a >= a_min - 1e-9) and np.all(res.a <= a_max + 1e-9)
        assert ControllerDiagnostics(res.diagnostics).eom_residual < 1e-6
        for r in law.avoidance_results():
            if r.hard_active and np.any(r.gradient):
                hard_ticks += 1
                # ∇h (q̇ + T_s q̈) ≥ ε
                assert r.gradient @ (v + law.period * res.qdd) >= r.epsilon - 1e-9
    if name == "spiderarm":
        assert hard_ticks > 0  # the wide hard band makes the hard row active: it was checked


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_backends_agree(robots, name):
    robot = robots[name]
    laws = {s: ReactiveLaw(robot, settings_for(name, s)) for s in ("daqp", "clarabel", "osqp")}
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, v, ref = random_tick(robot, rng)
        theta = theta_vector(np.zeros(robot.n), 1e-4, 0.05)
        z = {
            s: np.concatenate([law.step(q, v, ref, theta).qdd, law.step(q, v, ref, theta).a])
            for s, law in laws.items()
        }
        scale = max(1.0, np.abs(z["clarabel"]).max())
        np.testing.assert_allclose(z["daqp"], z["clarabel"], atol=1e-5 * scale)
        np.testing.assert_allclose(z["osqp"], z["clarabel"], atol=1e-3 * scale)


def test_beta_zero_is_expressible(robots):
    robot = robots["bmarm"]
    law = ReactiveLaw(robot, settings_for("bmarm"))
    theta = theta_vector(np.zeros(4), 1e-6, 0.0)
    assert theta[-1] == -np.inf
    q, v, ref = random_tick(robot, np.random.default_rng(12))
    assert law.step(q, v, ref, theta).status == OK


def test_infeasible_qp_is_a_status_not_an_exception(robots):
    robot = robots["bmarm"]
    law = ReactiveLaw(robot, settings_for("bmarm"))
    # q̈ is free, so only contradictory constraints make the QP infeasible: here bounds.
    law.a_max = np.full(robot.m, 9.0)  # below a_min = 10 N
    q, v, ref = random_tick(robot, np.random.default_rng(13))
    res = law.step(q, v, ref, theta_vector(np.zeros(4), 1e-6, 0.0))
    assert res.status == INFEASIBLE
    assert "infeasible" in res.reason
    assert np.all(np.isnan(res.a))


@pytest.mark.parametrize("solver", ["daqp", "clarabel", "osqp"])
def test_contradictory_hard_rows_are_infeasible_for_every_backend(solver):
    from drake_cable.control.qp import ReactiveQP
    from drake_cable.control.solvers import make_backend

    qp = ReactiveQP(2, 2, 2)
    qp.update(
        M=np.eye(2),
        B=np.eye(2),
        C=np.zeros(2),
        G=np.zeros(2),
        a_min=np.zeros(2),
        a_max=np.ones(2),
        qdd_T=np.zeros(2),
        qdd_A=np.zeros(2),
        alpha=1e-3,
        beta=0.0,
        W_a=np.ones(2),
        hard_rows=[(np.array([1.0, 0.0]), 1.0), (np.array([-1.0, 0.0]), 1.0)],  # q̈₁ ≥ 1 and q̈₁ ≤ −1
    )
    sol = make_backend(solver).solve(qp)
    assert sol.status != OK and sol.reason


def test_non_finite_input_is_a_status(robots):
    robot = robots["bmarm"]
    law = ReactiveLaw(robot, settings_for("bmarm"))
    q, v, ref = random_tick(robot, np.random.default_rng(14))
    q[1] = np.nan
    res = law.step(q, v, ref, theta_vector(np.zeros(4), 1e-6, 0.0))
    assert res.status == NONFINITE and ControllerDiagnostics(res.diagnostics).status == NONFINITE


def test_bad_settings_raise_value_errors(robots):
    with pytest.raises(ValueError, match="kp"):
        ReactiveLaw(robots["bmarm"], ControllerSettings(kp=[1, 2]))
    with pytest.raises(ValueError, match="unknown solver"):
        ReactiveLaw(robots["bmarm"], ControllerSettings(solver="gurobi"))
    with pytest.raises(ValueError, match="avoidance_form: unknown avoidance form"):
        ReactiveLaw(robots["bmarm"], ControllerSettings(avoidance_form="matlab"))
    with pytest.raises(ValueError, match="has no segment"):
        ReactiveLaw(
            robots["bmarm"],
            ControllerSettings(interference=InterferenceSettings(enabled=True, cable_bodies=["hand"])),
        )


def test_caspr_form_divides_the_avoiding_acceleration_by_n(robots):
    """With k1 = 1 CASPR's form differs from the paper's only by q̈_A / n: the QP's linear cost
    term −(q̈_T + β q̈_A) changes by β (1 − 1/n) q̈_A."""
    robot = robots["fastkit_planar"]
    rng = np.random.default_rng(3)
    q, v, ref = random_tick(robot, rng)
    beta = 0.1
    theta = theta_vector(np.zeros(robot.n), 1e-6, beta)
    out = {}
    for form in ("paper", "caspr"):
        s = settings_for("fastkit_planar")
        s.avoidance_form = form
        law = ReactiveLaw(robot, s)
        res = law.step(q, v, ref, theta)
        assert res.status == OK
        qdd_A = sum(r.weight * r.qdd for r in law.avoidance_results())  # each term's q̈_a, k1 = 1: same
        out[form] = (res.qdd, qdd_A, law.qp.c[: robot.n].copy())
    np.testing.assert_allclose(out["caspr"][1], out["paper"][1])
    assert np.abs(out["paper"][1]).max() > 1.0  # the damping term is not negligible here
    np.testing.assert_allclose(
        out["caspr"][2] - out["paper"][2], beta * (1 - 1 / robot.n) * out["paper"][1], rtol=1e-9, atol=1e-9
    )
    assert not np.allclose(out["caspr"][0], out["paper"][0], atol=1e-6)


@pytest.mark.parametrize("space", sorted(OPERATIONAL_SPACES))
def test_every_operational_space_type_gives_a_consistent_tick(space):
    model = two_body_model("spatial_xyz", operational_space=OPERATIONAL_SPACES[space])
    for body in model["bodies"]:  # a hybrid robot: every joint directly actuated, so the QP is feasible
        body["joint"]["actuated"] = True
    robot = dc.load_robot(parse_spec(model, f"{space}.yaml"))
    settings = ControllerSettings(
        kp=[50.0], kd=[10.0], kp_orientation=[20.0], manipulability=ManipulabilitySettings(enabled=False)
    )
    law = ReactiveLaw(robot, settings)
    space_rows = robot.operational_space
    if space_rows.has_orientation:
        np.testing.assert_array_equal(law.kp[space_rows.orientation_rows], 20.0)
    q = robot.q_initial + 0.05
    x, R = robot.operational_frame(q)
    reference = np.concatenate([x, np.zeros(2 * robot.r)])
    theta = theta_vector(np.zeros(robot.n), 1e-12, 0.0)  # efforts unbounded: q̈ = q̈_T
    result = law.step(q, np.zeros(robot.n), reference, theta)
    assert result.status == OK, result.reason
    assert ControllerDiagnostics(result.diagnostics).tracking_error == pytest.approx(0.0, abs=1e-12)
    assert ControllerDiagnostics(result.diagnostics).eom_residual < 1e-8
    orientation_error = ControllerDiagnostics(result.diagnostics).orientation_error
    assert (
        (orientation_error == pytest.approx(0.0, abs=1e-12))
        if space_rows.has_orientation
        else np.isnan(orientation_error)
    )
    # a reference displaced along each row is tracked at acceleration level: J q̈ ≈ K_p e
    shifted = reference.copy()
    shifted[: robot.r] += 0.01
    step = law.step(q, np.zeros(robot.n), shifted, theta)
    terms = robot.tick_terms(q, np.zeros(robot.n))
    from_error = law.kp * (shifted[: robot.r] - x) - terms.Jdot_v
    if space_rows.has_orientation:  # the orientation rows see the rotation-vector error
        from_error = law.kp * tracking_error(x, R, shifted[: robot.r], law.orientation) - terms.Jdot_v
    np.testing.assert_allclose(terms.J @ step.qdd, from_error, atol=1e-6)


def test_manipulability_needs_cables():
    """No cables (or no cable-driven coordinate): K(q) is undefined, the term is left out with a
    note and the tick runs on the joint efforts (the default settings enable the term)."""
    model = two_body_model("revolute_x", rotated=False)
    model["cables"] = []
    for body in model["bodies"]:
        body["joint"]["actuated"] = True
    robot = dc.load_robot(parse_spec(model))
    law = ReactiveLaw(robot, ControllerSettings())
    assert law.avoidances == [] and law.notes == [
        f"manipulability: left out, {robot.name} has no cables, so K(q) is undefined"
    ]
    assert (
        ReactiveLaw(robot, ControllerSettings(manipulability=ManipulabilitySettings(enabled=False))).notes
        == []
    )
    x = robot.operational_coordinates(robot.q_initial)
    result = law.step(
        robot.q_initial, np.zeros(2), np.concatenate([x, np.zeros(12)]), theta_vector(np.zeros(2), 1e-6, 0.0)
    )
    assert result.status == OK and result.a.shape == (2,)


def test_inputs_of_the_wrong_size_are_named(robots):
    robot = robots["bmarm"]
    law = ReactiveLaw(robot, settings_for("bmarm"))
    q, v, ref = random_tick(robot, np.random.default_rng(0))
    theta = theta_vector(np.zeros(robot.n), 1e-6, 0.1)
    assert law.step(q, v, ref, theta).status == OK
    with pytest.raises(ValueError, match=r"reference 9 \(x_d, ẋ_d, ẍ_d\), got shapes \(4,\), \(4,\), \(6,\)"):
        law.step(q, v, ref[:6], theta)
    with pytest.raises(ValueError, match="q and v need 4 numbers each"):
        law.step(q[:3], v, ref, theta)
