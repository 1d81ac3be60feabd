"""The tick's one compiled call up to the solve (``prepare_tick``) gives, bit for bit, what its
parts give one by one through their own Python entries: the model terms, each avoidance
function's slot, the stacked hard rows and q̈_A, and the QP's arrays; where Drake supplies
M, C, G the same call continues from them; failures are statuses."""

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
from drake_cable.control.diagnostics import GEOMETRY, NONFINITE, OK, ControllerDiagnostics
from drake_cable.control.qp import ReactiveQP
from drake_cable.control.reactive import ReactiveLaw
from drake_cable.model import robot as robot_module
from drake_cable.model.loader import parse_spec
from drake_cable.scenario import parse_scenario
from tests.test_control_reactive import UR3_LINKS, random_tick
from tests.test_model_geometry_at_a_pose import SLIDER

#: Every avoidance function each robot has, with hard bands wide enough to impose hard rows.
WIDE = dict(hard_band=5.0)
ALL_TERMS = {
    "bmarm": dict(
        joint_limits=JointLimitSettings(enabled=True, hard_limit=0.0, **WIDE),
        manipulability=ManipulabilitySettings(enabled=True, hard_limit=0.0, epsilon=0.01, **WIDE),
    ),
    "spiderarm": dict(
        interference=InterferenceSettings(enabled=True, cable_bodies=UR3_LINKS, hard_limit=0.1, **WIDE),
        joint_limits=JointLimitSettings(enabled=True),
        manipulability=ManipulabilitySettings(enabled=True, hard_limit=0.0, epsilon=0.01, **WIDE),
    ),
    "fastkit_planar": dict(
        interference=InterferenceSettings(
            enabled=True, body_pairs=[["platform", "base_1"], ["platform", "base_2"]], hard_limit=0.0, **WIDE
        ),
        joint_limits=JointLimitSettings(enabled=True, hard_limit=0.0, **WIDE),
        manipulability=ManipulabilitySettings(enabled=True),
    ),
}


def _settings(name, form="paper"):
    kp = {"bmarm": [200], "spiderarm": [40, 40, 40, 5, 5, 5], "fastkit_planar": [200]}[name]
    kd = {"bmarm": [28], "spiderarm": [12.6, 12.6, 12.6, 4.5, 4.5, 4.5], "fastkit_planar": [20]}[name]
    return ControllerSettings(kp=kp, kd=kd, avoidance_form=form, **ALL_TERMS[name])


def _by_parts(law, q, v, reference, theta):
    """The QP's arrays from the parts' own entries: the model terms, each function's
    ``evaluate`` on a fresh workspace, its hard row and weight as the paper writes them, and
    ``ReactiveQP.update``."""
    robot, n = law.robot, law.robot.n
    terms = robot.tick_terms(q, v)
    alpha, beta = np.exp(theta[n]), np.exp(theta[n + 1])
    results = [f.evaluate(terms, beta > 0.0) for f in law.avoidances]
    rows = [
        (law.period * r.gradient, r.epsilon - r.gradient @ v)
        for r in results
        if r.hard_active and np.any(r.gradient)
    ]
    qdd_A = np.zeros(n)
    for r in results:
        if r.weight == 1.0:
            qdd_A = qdd_A + r.qdd
        elif r.weight > 0.0:
            qdd_A = qdd_A + r.weight * r.qdd
    if law.form == "caspr":
        qdd_A = qdd_A / n
    qp = ReactiveQP(n, robot.m + robot.p, len(law.avoidances))
    qp.update(
        M=terms.M, B=terms.B, C=terms.C, G=terms.G, a_min=law.a_min, a_max=law.a_max, qdd_T=law._qdd_T,
        qdd_A=qdd_A, alpha=alpha, beta=beta, W_a=law.w_a, hard_rows=rows,
    )  # fmt: skip
    return terms, results, qp


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
@pytest.mark.parametrize("form", ["paper", "caspr"])
def test_the_compiled_tick_equals_its_parts(robots, name, form):
    robot = robots[name]
    law = ReactiveLaw(robot, _settings(name, form))
    assert [f.name for f in law.avoidances] == [k for k in ALL_TERMS["spiderarm"] if k in ALL_TERMS[name]]
    rng = np.random.default_rng(4)
    hard = 0
    for beta in (0.3, 0.0):
        for _ in range(4):
            q, v, ref = random_tick(robot, rng)
            theta = theta_vector(rng.uniform(-1, 1, robot.n), 1e-6, beta)
            res = law.step(q, v, ref, theta)
            assert res.status == OK, res.reason
            terms, results, qp = _by_parts(law, q, v, ref, theta)
            for got, want in zip(law.avoidance_results(), results, strict=True):
                assert (got.name, got.h, got.weight, got.hard_active, got.epsilon) == (
                    want.name, want.h, want.weight, want.hard_active, want.epsilon
                )  # fmt: skip
                assert got.detail == want.detail and got.diagnostics == want.diagnostics
                np.testing.assert_array_equal(got.gradient, want.gradient)
                np.testing.assert_array_equal(got.qdd, want.qdd)
            for field in ("H", "c", "A_eq", "b_eq", "lb", "ub", "A_in", "lb_in", "active"):
                np.testing.assert_array_equal(getattr(law.qp, field), getattr(qp, field), err_msg=field)
            assert law.qp.n_active == qp.n_active
            hard += qp.n_active
            for a, b in zip(law.qp.daqp_arrays(), qp.daqp_arrays()):
                np.testing.assert_array_equal(a, b)
            diag = ControllerDiagnostics(res.diagnostics)
            assert diag.hard_rows_active == qp.n_active
            for r in results:
                for key, value in r.diagnostics.items():
                    assert getattr(diag, key) == value
    assert hard > 0  # the wide hard bands put hard rows in: they were compared too


def test_with_drakes_dynamics_the_same_call_continues_from_them(robots, monkeypatch):
    compiled = ReactiveLaw(robots["spiderarm"], _settings("spiderarm"))
    monkeypatch.setattr(robot_module, "dynamics_coverage", lambda *args: "not covered (test)")
    refused = dc.load_robot("spiderarm")
    assert refused.dynamics_problem == "not covered (test)"
    law = ReactiveLaw(refused, _settings("spiderarm"))
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, v, ref = random_tick(refused, rng)
        theta = theta_vector(np.zeros(refused.n), 1e-6, 0.2)
        res, want = law.step(q, v, ref, theta), compiled.step(q, v, ref, theta)
        assert res.status == OK
        np.testing.assert_allclose(law.terms.M, compiled.terms.M, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(res.a, want.a, rtol=1e-7, atol=1e-7)
        _, _, qp = _by_parts(law, q, v, ref, theta)  # Drake's M, C, G on both sides
        np.testing.assert_array_equal(law.qp.A_eq, qp.A_eq)
        np.testing.assert_array_equal(law.qp.H, qp.H)


@pytest.mark.parametrize("drake_dynamics", [False, True])
def test_failures_are_statuses_and_leave_fresh_diagnostics(robots, monkeypatch, drake_dynamics):
    if drake_dynamics:
        monkeypatch.setattr(robot_module, "dynamics_coverage", lambda *args: "not covered (test)")
    robot = dc.load_robot("spiderarm") if drake_dynamics else robots["spiderarm"]
    law = ReactiveLaw(robot, _settings("spiderarm"))
    q, v, ref = random_tick(robot, np.random.default_rng(6))
    theta = theta_vector(np.zeros(robot.n), 1e-6, 0.2)
    assert law.step(q, v, ref, theta).status == OK
    bad_v = v.copy()
    bad_v[2] = np.nan
    res = law.step(q, bad_v, ref, theta)
    diag = ControllerDiagnostics(res.diagnostics)
    assert res.status == NONFINITE and diag.status == NONFINITE and np.all(np.isnan(res.a))
    assert diag.tracking_error == 0.0 and np.isnan(diag.delta_min)  # nothing of the last tick
    assert law.step(q, v, ref, theta).status == OK  # and the next good tick is a tick again
    # undefined geometry (a cable of zero length at q = 1): the slider of the geometry tests
    slider = dc.load_robot(parse_spec(SLIDER, "slider.yaml"))
    assert (slider.dynamics_problem is not None) == drake_dynamics
    law = ReactiveLaw(slider, parse_scenario("robot: bmarm\n", "s.yaml").controller)
    theta = np.array([0.0, np.log(1e-6), -np.inf])
    reference = np.array([0.2, 0.0, 0.0])
    assert law.step(np.array([0.2]), np.zeros(1), reference, theta).status == OK
    res = law.step(np.array([1.0]), np.zeros(1), reference, theta)
    assert res.status == GEOMETRY and "cable 'up'" in res.reason
    assert ControllerDiagnostics(res.diagnostics).tracking_error == 0.0
