"""The joint types of the model format, each a stack of single-DoF revolute/prismatic joints.

Every joint type keeps v = q̇: it is built as a chain of single-DoF joints through massless
bodies, one coordinate each (models/README.md has the table, with the CASPR names). A stack
lists its single-DoF joints from the parent side to the child side as ``(kind, axis,
coordinate)``: kind ``"R"`` (revolute) or ``"P"`` (prismatic); axis ``"x"``, ``"y"``, ``"z"``
of the joint frame, or ``None`` for the joint's own ``axis`` field (types ``revolute`` and
``prismatic``); coordinate the index of its variable within the joint's q. For every type but
``spherical_fixed_xyz`` the stack order is the coordinate order.

Translations therefore act along the joint-frame axes before the rotations (the parent axes
when the joint has no ``rotation``), and rotations compose intrinsically in stack order
(``spherical_xyz`` is R = Rx(α)·Ry(β)·Rz(γ)). ``spherical_fixed_xyz`` (CASPR's S_FIXED_XYZ) is
R = Rz(γ)·Ry(β)·Rx(α) with q = (α, β, γ): rotations about the fixed joint-frame x, then y, then
z axes, i.e. Drake's roll-pitch-yaw angles, but with the angle rates as velocities.

Nothing here touches Drake.
"""

from __future__ import annotations

#: Joint type → its single-DoF stack, parent side first: (kind, axis or None, coordinate).
JOINT_TYPES: dict[str, tuple[tuple[str, str | None, int], ...]] = {
    "revolute_x": (("R", "x", 0),),
    "revolute_y": (("R", "y", 0),),
    "revolute_z": (("R", "z", 0),),
    "revolute": (("R", None, 0),),
    "prismatic_x": (("P", "x", 0),),
    "prismatic_y": (("P", "y", 0),),
    "prismatic_z": (("P", "z", 0),),
    "prismatic": (("P", None, 0),),
    "prismatic_xy": (("P", "x", 0), ("P", "y", 1)),
    "prismatic_xz": (("P", "x", 0), ("P", "z", 1)),
    "prismatic_yz": (("P", "y", 0), ("P", "z", 1)),
    "prismatic_xyz": (("P", "x", 0), ("P", "y", 1), ("P", "z", 2)),
    "universal_xy": (("R", "x", 0), ("R", "y", 1)),
    "universal_xz": (("R", "x", 0), ("R", "z", 1)),
    "universal_yz": (("R", "y", 0), ("R", "z", 1)),
    "spherical_xyz": (("R", "x", 0), ("R", "y", 1), ("R", "z", 2)),
    "spherical_fixed_xyz": (("R", "z", 2), ("R", "y", 1), ("R", "x", 0)),
    "planar_xy": (("P", "x", 0), ("P", "y", 1), ("R", "z", 2)),
    "planar_xz": (("P", "x", 0), ("P", "z", 1), ("R", "y", 2)),
    "planar_yz": (("P", "y", 0), ("P", "z", 1), ("R", "x", 2)),
    "spatial_xyz": (
        ("P", "x", 0),
        ("P", "y", 1),
        ("P", "z", 2),
        ("R", "x", 3),
        ("R", "y", 4),
        ("R", "z", 5),
    ),
}

#: A zero-DoF joint: the body is welded to its parent and merged into it at load
#: (:mod:`drake_cable.model.fixed_bodies`).
FIXED = "fixed"

#: Types with an ``axis`` field (an arbitrary unit axis of the joint frame).
AXIS_TYPES = ("revolute", "prismatic")

#: Joint types that cannot keep v = q̇ (or have no single-DoF stack), with the alternative
#: to name in the error. Keys are lower case; CASPR's and Drake's names are both listed.
REFUSED_JOINT_TYPES: dict[str, str] = {
    "s_quaternion": "a quaternion joint (4 coordinates, velocities = angular velocity, v ≠ q̇)",
    "spherical_quaternion": "a quaternion joint (4 coordinates, velocities = angular velocity, v ≠ q̇)",
    "spherical": "CASPR's quaternion spherical joint (velocities = angular velocity, v ≠ q̇)",
    "ball": "a ball joint (quaternion or angular-velocity velocities, v ≠ q̇)",
    "ball_rpy": "Drake's BallRpyJoint (velocities = angular velocity, v ≠ q̇)",
    "spatial_quaternion": "a quaternion floating joint (velocities = spatial velocity, v ≠ q̇)",
    "spatial": "CASPR's quaternion spatial joint (velocities = spatial velocity, v ≠ q̇)",
    "quaternion_floating": "a quaternion floating joint (velocities = spatial velocity, v ≠ q̇)",
    "floating": "a floating joint (velocities = spatial velocity, v ≠ q̇)",
    "free": "a free joint (velocities = spatial velocity, v ≠ q̇)",
    "rpy_floating": "Drake's RpyFloatingJoint (velocities = spatial velocity, v ≠ q̇)",
    "screw": "a screw joint (a translation coupled to its rotation, no single-DoF stack)",
}

#: What to use instead of a refused type, by what it moves.
_ROTATION_ALTERNATIVE = "spherical_xyz (R = Rx·Ry·Rz) or spherical_fixed_xyz (R = Rz·Ry·Rx, roll-pitch-yaw)"
_SPATIAL_ALTERNATIVE = "spatial_xyz (x, y, z, then R = Rx·Ry·Rz)"
REFUSED_ALTERNATIVES: dict[str, str] = {
    "s_quaternion": _ROTATION_ALTERNATIVE,
    "spherical_quaternion": _ROTATION_ALTERNATIVE,
    "spherical": _ROTATION_ALTERNATIVE,
    "ball": _ROTATION_ALTERNATIVE,
    "ball_rpy": "spherical_fixed_xyz (the same roll-pitch-yaw angles, with their rates as velocities)",
    "spatial_quaternion": _SPATIAL_ALTERNATIVE,
    "spatial": _SPATIAL_ALTERNATIVE,
    "quaternion_floating": _SPATIAL_ALTERNATIVE,
    "floating": _SPATIAL_ALTERNATIVE,
    "free": _SPATIAL_ALTERNATIVE,
    "rpy_floating": _SPATIAL_ALTERNATIVE,
    "screw": "a revolute joint (and the translation as a separate prismatic joint if it is independent)",
}


def refusal(joint_type: str) -> str | None:
    """Why ``joint_type`` cannot be used and what to use instead, or None if it is not refused."""
    key = joint_type.lower()
    if key not in REFUSED_JOINT_TYPES:
        return None
    return f"{REFUSED_JOINT_TYPES[key]} is not supported (every joint keeps v = q̇); use {REFUSED_ALTERNATIVES[key]}"


def dofs(joint_type: str) -> int:
    """Number of coordinates of a joint type (0 for ``fixed``)."""
    return 0 if joint_type == FIXED else len(JOINT_TYPES[joint_type])


def coordinate_labels(joint_type: str) -> list[str]:
    """Per coordinate (in q order): ``<kind><axis>``, e.g. ``Rx``, or ``R``/``P`` for an axis type."""
    stack = JOINT_TYPES[joint_type]
    labels = [""] * len(stack)
    for kind, axis, coordinate in stack:
        labels[coordinate] = kind + (axis or "")
    return labels
