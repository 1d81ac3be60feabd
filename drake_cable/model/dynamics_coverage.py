"""Whether the compiled dynamics terms (:mod:`drake_cable.kernels.dynamics` on a robot's
:class:`~drake_cable.model.dynamics_tables.DynamicsTables`) reproduce its Drake plant's M, C, G.

The kernel models exactly what :func:`~drake_cable.model.plant.build_plant` puts in a plant: one
single-DoF revolute or prismatic joint per coordinate, each with its own child body (massless
inside a joint's stack), rigid-body inertias and uniform gravity. Anything else that enters
Drake's ``CalcMassMatrix``, ``CalcBiasTerm`` or ``CalcGravityGeneralizedForces`` would make
the two differ: other joint types or extra (welded) bodies, actuators with reflected (rotor)
inertia, another gravity vector. :func:`dynamics_coverage` checks those on the plant, then
compares both at a few seeded states; it returns None when the kernel covers the robot, else
the reason (the caller keeps Drake's terms). Joint damping and force elements enter none of
the three (Drake applies them as forces) and are not checked.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JointActuatorIndex, PrismaticJoint, RevoluteJoint

from drake_cable.kernels.dynamics import dynamics_terms
from drake_cable.kernels.kinematics import joint_kinematics
from drake_cable.model.dynamics_tables import DynamicsTables
from drake_cable.model.plant import PlantInfo

#: Largest difference accepted, relative to the norm of Drake's term (Frobenius for M). On
#: every robot tested, CASPR's 24-joint snakes included, the two agree to ~3e-15
#: (tests/test_kernels_dynamics.py); the bound leaves room for longer chains and harder
#: states. A modelling difference (a mass property, an axis) shows as far more; the structural
#: checks catch the rest.
TOLERANCE = 1e-8


def drake_terms(info: PlantInfo, context, q: np.ndarray, v: np.ndarray):
    """(M, C, G) from Drake at (q, v) (model order in and out), on ``context``."""
    plant = info.plant
    plant.SetPositionsAndVelocities(context, np.concatenate([info.to_drake_q(q), info.to_drake_v(v)]))
    index = info.v_index
    M = plant.CalcMassMatrix(context)[np.ix_(index, index)]
    C = plant.CalcBiasTerm(context)[index]
    G = -plant.CalcGravityGeneralizedForces(context)[index]
    return M, C, G


def kernel_terms(tables: DynamicsTables, q: np.ndarray, v: np.ndarray):
    """(M, C, G) from the compiled kernel at (q, v), model order."""
    q = np.ascontiguousarray(q, dtype=float)
    v = np.ascontiguousarray(v, dtype=float)
    R, p, a, o = joint_kinematics(q, *tables.tree.kernel_arguments)
    return dynamics_terms(*tables.kernel_arguments, R, p, a, o, v)


def _structure_problem(info: PlantInfo, tables: DynamicsTables) -> str | None:
    plant = info.plant
    n = tables.tree.n
    if plant.num_positions() != n or plant.num_velocities() != n:
        return f"the plant has {plant.num_positions()} positions and {plant.num_velocities()} velocities, the tree {n} joints"
    if plant.num_bodies() != n + 1:
        return f"the plant has {plant.num_bodies() - 1} bodies besides the world, not one per joint ({n})"
    for joint in info.joints:
        if not isinstance(joint, RevoluteJoint | PrismaticJoint):
            return f"joint {joint.name()!r} is a {type(joint).__name__}, not a revolute or prismatic joint"
    if plant.num_joints() != n:
        return f"the plant has {plant.num_joints()} joints, not {n} (welds?)"
    for i in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        if actuator.default_reflected_inertia() != 0.0:
            return f"actuator {actuator.name()!r} has a reflected inertia (it enters Drake's mass matrix)"
    gravity = np.asarray(plant.gravity_field().gravity_vector())
    if not np.array_equal(gravity, tables.gravity):
        return f"the plant's gravity {gravity.tolist()} is not the tables' {tables.gravity.tolist()} m/s^2"
    return None


def dynamics_coverage(
    info: PlantInfo,
    tables: DynamicsTables,
    q_initial: np.ndarray | None = None,
    *,
    states: int = 3,
    seed: int = 0,
    tolerance: float = TOLERANCE,
) -> str | None:
    """None if the kernel gives the plant's M, C and G, else why not (module docstring).

    Compares at ``q_initial`` (zeros if None) with a seeded random q̇, then at ``states``
    seeded random states (q uniform in [−π, π] rad or m, q̇ standard normal); a term differs
    when its largest difference exceeds ``tolerance`` times the norm of Drake's (or of M, if
    that term is zero)."""
    problem = _structure_problem(info, tables)
    if problem is not None:
        return problem
    n = tables.tree.n
    rng = np.random.default_rng(seed)
    start = np.zeros(n) if q_initial is None else np.asarray(q_initial, dtype=float)
    samples = [(start, rng.normal(size=n))]
    samples += [(rng.uniform(-np.pi, np.pi, n), rng.normal(size=n)) for _ in range(states)]
    context = info.plant.CreateDefaultContext()
    for q, v in samples:
        expected = drake_terms(info, context, q, v)
        got = kernel_terms(tables, q, v)
        scale_M = float(np.linalg.norm(expected[0]))
        for name, e, g in zip(("M", "C", "G"), expected, got):
            scale = float(np.linalg.norm(e)) or scale_M
            diff = float(np.max(np.abs(e - g), initial=0.0))
            if not diff <= tolerance * scale:
                return (
                    f"the compiled {name} differs from Drake's by {diff:.3g} "
                    f"({diff / scale if scale else np.inf:.3g} of its norm) at q = {np.round(q, 6).tolist()}"
                )
    return None
