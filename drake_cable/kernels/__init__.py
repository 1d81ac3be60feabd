"""Compiled numerical kernels (numba, ``cache=True``): the hot arithmetic of a control tick and
of the cable force system, free of Drake and of the project's other layers.

Every module here imports only numpy, numba, math and other modules of this package. They are
compiled ahead, at install time, by ``drake-cable compile`` (short runs that reach every kernel
family, into numba's cache); :mod:`~drake_cable.kernels.cache` drops that cache when any source
of the package changed, since numba only notices a change of a kernel's own file. The callers
(the robot model, the control tick, the LeafSystems) own the data and pass preallocated
arrays; the kernels write into them, so one control tick makes two compiled calls (up to the
solve, and the solution's check) and allocates little. The control tick's products of small matrices (m ≤ 8
cables, n ≤ 12 coordinates) are written as loops, not numpy's ``@`` (each a BLAS call and an
allocation), and the manipulability gradient's SVD is a Jacobi SVD
(:mod:`~drake_cable.kernels.small_linalg`); tests/test_kernels_*.py compare each with the numpy
products to 1e-12 relative.

Modules: :mod:`~drake_cable.kernels.kinematics` (joint tree, point Jacobians and biases),
:mod:`~drake_cable.kernels.swivel_pulley`, :mod:`~drake_cable.kernels.cables` (geometry, L,
wrenches and generalized forces), :mod:`~drake_cable.kernels.cable_derivatives` (∂L/∂q),
:mod:`~drake_cable.kernels.tick` (every kinematic term of one tick in one call),
:mod:`~drake_cable.kernels.dynamics` (M, C(q, q̇)q̇, G from the joint frames, in the tick where they
cover the robot),
:mod:`~drake_cable.kernels.rotations`, :mod:`~drake_cable.kernels.tracking`,
:mod:`~drake_cable.kernels.segments`, :mod:`~drake_cable.kernels.small_linalg` (a thin SVD),
:mod:`~drake_cable.kernels.avoidance` (manipulability,
interference, joint limits, each into its slot, and the slots stacked),
:mod:`~drake_cable.kernels.qp` (the reactive QP's arrays), :mod:`~drake_cable.kernels.reactive_tick`
(the control tick up to the solve in one call) and
:mod:`~drake_cable.kernels.actuation` (the cable force system's output); :mod:`~drake_cable.kernels.entry`
(a kernel's compiled entry point, called without numba's per-call dispatch).
"""

from drake_cable.kernels.cache import KERNELS, drop_stale_cache

drop_stale_cache(KERNELS)
