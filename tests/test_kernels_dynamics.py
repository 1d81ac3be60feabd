"""The compiled M, C(q, q̇)q̇ and G (drake_cable/kernels/dynamics.py, with the tables of
drake_cable/model/dynamics_tables.py and the check of drake_cable/model/dynamics_coverage.py)
against Drake's CalcMassMatrix, CalcBiasTerm and −CalcGravityGeneralizedForces in model order:
the bundled robots, every joint type in rotated frames (tests/model_cases.py), a branching
tree, a model with fixed (welded) bodies merged into their hosts, multibody files, and every
robot of CASPR's library that loads.

Two comparisons: the kernel fed with Drake's own body poses and joint frames (the dynamics
alone: 1e-12 of each term's norm on every robot), and the kernel fed with the compiled
kinematics, as the control tick would (1e-12 on every robot, CASPR's 24-joint snakes included:
the compiled kinematics compose each rotation about the joint's own unit axis, so they stay
orthogonal along long chains)."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, SpatialInertia, UnitInertia

import drake_cable as dc
from drake_cable.errors import ModelError
from drake_cable.kernels.dynamics import dynamics_terms
from drake_cable.kernels.kinematics import joint_kinematics
from drake_cable.model.caspr import import_caspr_folder
from drake_cable.model.dynamics_coverage import drake_terms, dynamics_coverage, kernel_terms
from drake_cable.model.dynamics_tables import GRAVITY, build_dynamics_tables
from drake_cable.model.kinematic_tree import build_kinematic_tree
from drake_cable.model.loader import parse_spec
from drake_cable.model.plant import PlantInfo
from tests.caspr_fixtures import caspr_reference
from tests.conftest import TEST_MODELS
from tests.model_cases import all_joint_cases
from tests.test_model_fixed_bodies import welded_model
from tests.test_model_multibody_file import head_model, mjcf_model, planar_model

TOL = 1e-12
STATES = 6
REPO = Path(__file__).resolve().parents[1]


def _library_robots(tmp: Path) -> dict:
    """Every model of CASPR's library (as scripts/caspr_library.py lists them) that imports."""
    spec = importlib.util.spec_from_file_location("caspr_library", REPO / "scripts" / "caspr_library.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["caspr_library"] = module
    spec.loader.exec_module(module)
    robots = {}
    for entry in module.library_entries(caspr_reference() / "library"):
        if entry.found is None:
            continue
        key = entry.listed.replace("/", "_")
        try:
            robots[f"caspr:{entry.listed}"] = import_caspr_folder(entry.found, tmp / f"{key}.yaml").robot
        except ModelError:
            continue  # refused at import (docs/caspr_library.md says why)
    return robots


@pytest.fixture(scope="module")
def all_robots(tmp_path_factory):
    out = {name: dc.load_robot(name) for name in ("bmarm", "spiderarm", "fastkit_planar", "acrobot_cables")}
    out.update({f"case:{k}": dc.load_robot(parse_spec(v, f"{k}.yaml")) for k, v in all_joint_cases().items()})
    out["branching"] = dc.load_robot(TEST_MODELS / "branching.yaml")
    out["welded"] = dc.load_robot(parse_spec(welded_model(), "welded.yaml"))  # fixed bodies merged
    for name, model in (("planar_urdf", planar_model()), ("head_sdf", head_model()), ("mjcf", mjcf_model())):
        out[f"multibody:{name}"] = dc.load_robot(parse_spec(model, "mb.yaml"))
    out.update(_library_robots(tmp_path_factory.mktemp("caspr")))
    return out


def _states(robot, seed=0, count=STATES):
    rng = np.random.default_rng(seed)
    yield robot.q_initial, rng.normal(size=robot.n)
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, robot.n), 2.0 * rng.normal(size=robot.n)


def _relative(expected, got, v) -> list[float]:
    """Largest differences of M, C, G, each relative to the norm of Drake's term; a term that
    is exactly zero in Drake (a planar robot's G, sometimes C) against ‖M‖·(‖q̇‖² or |g|)."""
    M = float(np.linalg.norm(expected[0]))
    natural = (M, M * max(float(v @ v), 1.0), M * 9.81)
    out = []
    for e, g, fallback in zip(expected, got, natural):
        scale = float(np.linalg.norm(e)) or fallback
        out.append(float(np.max(np.abs(e - g), initial=0.0)) / scale)
    return out


def _drake_kinematics(robot, context):
    """(R, p, a, o) per joint from Drake's plant at the context's state: each joint's child body
    pose, its frame-on-parent origin and the model axis turned by that frame."""
    n = robot.n
    R, p, a, o = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k, joint in enumerate(robot.info.joints):
        X = joint.child_body().EvalPoseInWorld(context)
        F = joint.frame_on_parent().CalcPoseInWorld(context)
        R[k], p[k] = X.rotation().matrix(), X.translation()
        o[k], a[k] = F.translation(), F.rotation().matrix() @ robot.kinematic_tree.axis[k]
    return R, p, a, o


def test_the_robots_cover_what_the_issue_asks_for(all_robots):
    """Bundled robots, CASPR's library, prismatic joints, rotated frames, a permuted order."""
    names = set(all_robots)
    assert {"bmarm", "spiderarm", "fastkit_planar", "acrobot_cables"} <= names
    assert sum(name.startswith("caspr:") for name in names) >= 50  # 54 import today
    assert any((~r.kinematic_tree.revolute).any() for r in all_robots.values())
    assert any(r.kinematic_tree.rotated.any() for r in all_robots.values())
    assert any(not r.info.identity for r in all_robots.values())  # MickMultiIFW, branching cases


def test_the_kernel_on_drakes_kinematics_gives_drakes_terms(all_robots):
    worst = {}
    for name, robot in all_robots.items():
        tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
        context = robot.plant.CreateDefaultContext()
        for q, v in _states(robot, seed=1):
            expected = drake_terms(robot.info, context, q, v)  # sets the context's state
            got = dynamics_terms(*tables.kernel_arguments, *_drake_kinematics(robot, context), v)
            worst[name] = max(worst.get(name, 0.0), *_relative(expected, got, v))
    bad = {name: w for name, w in worst.items() if not w <= TOL}
    assert not bad, bad


def test_the_kernel_on_the_compiled_kinematics_gives_drakes_terms(all_robots):
    worst = {}
    for name, robot in all_robots.items():
        tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
        context = robot.plant.CreateDefaultContext()
        for q, v in _states(robot, seed=2):
            rel = _relative(drake_terms(robot.info, context, q, v), kernel_terms(tables, q, v), v)
            worst[name] = max(worst.get(name, 0.0), *rel)
    bad = {n: w for n, w in worst.items() if not w <= TOL}
    assert not bad, bad
    assert max(all_robots[n].n for n in worst) >= 24  # the long chains were among them


def test_the_coverage_check_accepts_every_robot(all_robots):
    for name, robot in all_robots.items():
        tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
        assert dynamics_coverage(robot.info, tables, robot.q_initial) is None, name


def test_the_ticks_in_place_terms_and_the_allocating_form_agree_bitwise(all_robots):
    """The control tick writes M, C, G into its workspace (``tick_kinematics``): whatever the
    arrays held before, it gives the allocating form's values bit for bit."""
    robot = all_robots["spiderarm"]
    tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
    q, v = robot.q_initial + 0.1, np.linspace(-1.0, 1.0, robot.n)
    terms = robot.tick_workspace()
    for array in (terms.M, terms.C, terms.G):
        array.fill(np.nan)  # stale contents must not matter
    robot.update_tick_terms(terms, q, v)
    R, p, a, o = joint_kinematics(q, *robot.kinematic_tree.kernel_arguments)
    expected = dynamics_terms(*tables.kernel_arguments, R, p, a, o, v)
    for x, y in zip((terms.M, terms.C, terms.G), expected):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(terms.M, terms.M.T)


def test_the_tables_hold_each_body_on_the_last_joint_of_its_stack(all_robots):
    robot = all_robots["case:spatial_xyz_rotated"]
    tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
    tree = robot.kinematic_tree
    assert np.count_nonzero(tables.mass) == len(tree.body_names)
    for body, k in zip(robot.spec.bodies, tree.body_joint):
        assert tables.mass[k] == body.mass
        np.testing.assert_array_equal(tables.com[k], body.com)
        np.testing.assert_array_equal(tables.inertia[k], body.inertia)
    np.testing.assert_array_equal(tables.gravity, GRAVITY)
    assert not tables.mass.flags.writeable and tables.kernel_arguments[3].flags.writeable


def test_the_coverage_check_names_tables_that_differ(all_robots):
    robot = all_robots["bmarm"]
    tables = build_dynamics_tables(robot.spec, robot.kinematic_tree)
    heavier = dataclasses.replace(tables, mass=tables.mass * 1.001)
    reason = dynamics_coverage(robot.info, heavier, robot.q_initial)
    assert reason is not None and reason.startswith("the compiled M differs from Drake's")
    moon = dataclasses.replace(tables, gravity=np.array([0.0, 0.0, -1.62]))
    assert "gravity" in dynamics_coverage(robot.info, moon)


def _one_joint(extra: str):
    """A one-joint robot's tables and a hand-built plant of it with ``extra``: a welded body or
    an actuator with reflected inertia (neither of which build_plant makes)."""
    model = {
        "name": "one",
        "bodies": [
            {
                "name": "arm",
                "mass": 1.0,
                "com": [0.2, 0.0, 0.0],
                "inertia": [0.01, 0.02, 0.02, 0, 0, 0],
                "joint": {"type": "revolute_y", "parent": "world", "location": [0, 0, 1]},
            }
        ],
        "cables": [
            {
                "name": "c",
                "f_max": 100,
                "route": [{"world": [0, 0, 2]}, {"body": "arm", "point": [0.3, 0, 0]}],
            }
        ],
        "operational_space": {"type": "position", "body": "arm", "axes": "xz"},
    }
    spec = parse_spec(model, "one.yaml")
    tree = build_kinematic_tree(spec)
    plant = MultibodyPlant(0.0)
    inertia = SpatialInertia(1.0, [0.2, 0.0, 0.0], UnitInertia(0.01, 0.06, 0.06))
    arm = plant.AddRigidBody("arm", inertia)
    joint = plant.AddJoint(RevoluteJoint("j", plant.world_frame(), arm.body_frame(), [0.0, 1.0, 0.0]))
    if extra == "weld":
        tip = plant.AddRigidBody("tip", SpatialInertia.SolidSphereWithMass(0.5, 0.05))
        plant.WeldFrames(arm.body_frame(), tip.body_frame(), RigidTransform([0.4, 0.0, 0.0]))
    else:
        actuator = plant.AddJointActuator("motor", joint)
        actuator.set_default_rotor_inertia(1e-4)
        actuator.set_default_gear_ratio(50.0)
    plant.Finalize()
    info = PlantInfo(plant, {}, [joint], np.array([0]), np.array([0]), True)
    return info, build_dynamics_tables(spec, tree)


def test_the_coverage_check_refuses_a_welded_body_and_reflected_inertia():
    info, tables = _one_joint("weld")
    assert "bodies besides the world" in dynamics_coverage(info, tables)
    info, tables = _one_joint("actuator")
    assert "reflected inertia" in dynamics_coverage(info, tables)
