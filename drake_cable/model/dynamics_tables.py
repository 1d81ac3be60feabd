"""`DynamicsTables`: the mass properties of a robot's joint tree, one row per single-DoF joint,
for the compiled dynamics terms (:mod:`drake_cable.kernels.dynamics`).

Joint k's row holds its child body's mass [kg], centre of mass [m] and central inertia [kg·m²],
both in the child body frame: the model body's own (``BodySpec.mass``, ``com``, ``inertia``, with
its fixed bodies already merged in at load) on the joint that carries it (``KinematicTree.body_joint``,
the last joint of its stack), zero on the other joints of a stack (their children are the
massless bodies of :func:`~drake_cable.model.plant.build_plant`). Gravity is the plant's,
:data:`GRAVITY`. Nothing here touches Drake; whether the tables reproduce a plant's M, C and G
is :func:`~drake_cable.model.dynamics_coverage.dynamics_coverage`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from drake_cable.model.kinematic_tree import KinematicTree
from drake_cable.model.schema import RobotSpec

#: The gravity vector in the world frame [m/s²]: 9.81 along −z (Drake's default, which the plant keeps).
GRAVITY = np.array([0.0, 0.0, -9.81])


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class DynamicsTables:
    """Per joint (model order) the mass properties of its child body (module docstring).

    Attributes:
        mass: (n,) [kg], 0 for a massless child.
        com: (n, 3) centre of mass in the child body frame [m].
        inertia: (n, 3, 3) inertia about the centre of mass, in the child body frame [kg·m²].
        gravity: (3,) world gravity vector [m/s²].
        tree: the robot's kinematic tree.
    """

    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    gravity: np.ndarray
    tree: KinematicTree

    @cached_property
    def kernel_arguments(self) -> tuple:
        """(order, parent, revolute, mass, com, inertia, gravity): the tables of
        :func:`~drake_cable.kernels.dynamics.dynamics_terms_into` (``DYNAMICS_ARGUMENTS``), as
        writable copies (numba dispatches read-only arrays more slowly). Never modify them."""
        k = self.tree.kernel
        return (
            k.order,
            k.parent,
            k.revolute,
            np.array(self.mass),
            np.array(self.com),
            np.array(self.inertia),
            np.array(self.gravity),
        )


def build_dynamics_tables(spec: RobotSpec, tree: KinematicTree) -> DynamicsTables:
    """The dynamics tables of a validated model and its kinematic tree."""
    n = tree.n
    mass = np.zeros(n)
    com = np.zeros((n, 3))
    inertia = np.zeros((n, 3, 3))
    for body, k in zip(spec.bodies, tree.body_joint):
        if body.mass == 0.0:  # a massless body has zero inertia (the loader's rule)
            continue
        mass[k] = body.mass
        com[k] = body.com
        upper = np.triu(body.inertia)  # Drake reads the upper triangle (``RotationalInertia``)
        inertia[k] = upper + np.triu(upper, 1).T
    return DynamicsTables(_frozen(mass), _frozen(com), _frozen(inertia), _frozen(GRAVITY), tree)
