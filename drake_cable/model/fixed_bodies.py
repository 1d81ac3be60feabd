"""Bodies welded to their parents (joint type ``fixed``, Drake's weld joints) and named frames.

A fixed body adds no coordinate, so it is merged into its **host**, the first ancestor that
has a moving joint (or the world): its mass, centre of mass and inertia are added to the
host's (nothing is added when the host is the world), its children are re-attached to the
host with their joint frames composed through it, its segment (if any) moves to the host
(which must not have its own), and its name becomes a :class:`~drake_cable.model.schema.BodyFrame`
of the host. Cables and operational spaces that name it are resolved to the host at load
(:func:`resolve_frame`), so nothing downstream ever sees a fixed body. Nothing here touches
Drake.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.model.inertia import combine, inertia_problem, re_express
from drake_cable.model.joint_types import FIXED
from drake_cable.model.schema import WORLD, BodyFrame, BodySpec

_EYE = np.eye(3)
_ZERO = np.zeros(3)


def merge_fixed_bodies(
    file: str, bodies: list[BodySpec], paths: list[str], frames: dict[str, BodyFrame]
) -> tuple[list[BodySpec], dict[str, BodyFrame]]:
    """(bodies, frames) with every fixed body merged into its host (see the module docstring).

    Args:
        file: the model file (for errors).
        bodies: all bodies, tree-checked; ``paths[i]`` is the field path of ``bodies[i]``.
        frames: named frames fixed in (possibly fixed) bodies, in those bodies' frames.

    Returns:
        The moving bodies (file order) and every named frame, now fixed in moving bodies or the
        world.
    """
    by_name = {b.name: i for i, b in enumerate(bodies)}
    memo: dict[str, tuple[str, np.ndarray, np.ndarray]] = {}

    def in_host(name: str) -> tuple[str, np.ndarray, np.ndarray]:
        """(host, R_HB, p_HB) of body ``name``'s frame B in its host H."""
        if name == WORLD or bodies[by_name[name]].joint.type != FIXED:
            return name, _EYE, _ZERO
        if name not in memo:
            joint = bodies[by_name[name]].joint
            host, R, p = in_host(joint.parent)
            memo[name] = (host, R @ joint.rotation, R @ joint.location + p)
        return memo[name]

    merged = {b.name: [b.mass, b.com, b.inertia, b.segment] for b in bodies if b.joint.type != FIXED}
    out_frames: dict[str, BodyFrame] = {}
    for i, b in enumerate(bodies):
        if b.joint.type != FIXED:
            continue
        host, R, p = in_host(b.name)
        out_frames[b.name] = BodyFrame(host, R, p)
        if host == WORLD:
            if b.segment is not None:
                raise ModelError(
                    file, f"{paths[i]}.segment", f"body {b.name!r} is fixed to the world: it has no segment"
                )
            continue
        acc = merged[host]
        if b.mass > 0.0:
            acc[0], acc[1], acc[2] = combine(
                acc[0], acc[1], acc[2], b.mass, R @ b.com + p, re_express(b.inertia, R)
            )
        if b.segment is not None:
            if acc[3] is not None:
                raise ModelError(
                    file,
                    f"{paths[i]}.segment",
                    f"body {b.name!r} is fixed to {host!r}, which already has a segment (one per moving body)",
                )
            acc[3] = b.segment @ R.T + p
    for name, frame in frames.items():
        host, R, p = in_host(frame.body)
        out_frames[name] = (
            frame if host == frame.body else BodyFrame(host, R @ frame.rotation, R @ frame.location + p)
        )
    out = []
    for i, b in enumerate(bodies):
        if b.joint.type == FIXED:
            continue
        mass, com, inertia, segment = merged[b.name]
        if mass != b.mass:
            problem = inertia_problem(mass, inertia)
            if problem is not None:  # unreachable for valid parts; kept as a guard
                raise ModelError(file, paths[i], f"merged with its fixed bodies: {problem}")
        joint = b.joint
        if joint.parent != WORLD and bodies[by_name[joint.parent]].joint.type == FIXED:
            host, R, p = in_host(joint.parent)
            joint = dataclasses.replace(
                joint, parent=host, rotation=R @ joint.rotation, location=R @ joint.location + p
            )
        out.append(dataclasses.replace(b, mass=mass, com=com, inertia=inertia, segment=segment, joint=joint))
    return out, out_frames


def resolve_frame(
    name: str, body_names, frames: dict[str, BodyFrame]
) -> tuple[str, np.ndarray | None, np.ndarray | None] | None:
    """(body, R_BF, p_BF) of the frame called ``name``: a moving body itself (then R and p are
    None), a named frame, or None if the name is unknown. ``body`` may be ``"world"``."""
    if name in frames:
        f = frames[name]
        return f.body, f.rotation, f.location
    if name in body_names:
        return name, None, None
    return None
