"""Load a model file: read it, validate everything, and return a :class:`RobotSpec`.

:func:`load_spec` reads the YAML file (format: ``models/README.md``); the bodies and joints come
either from its ``bodies`` list or from a URDF/SDFormat/MJCF file parsed by Drake
(``multibody``, :mod:`drake_cable.model.multibody_file`). Every problem raises one
:class:`~drake_cable.errors.ModelError` whose message is ``FILE: FIELD: what is wrong``, before
any plant is built. What only shows at a pose (the mass matrix, cable geometry at
``q_initial``) is checked when the robot is built (:mod:`drake_cable.model.robot`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.files.safe_yaml import load_yaml, read_yaml
from drake_cable.model.fixed_bodies import merge_fixed_bodies, resolve_frame
from drake_cable.model.joint_types import coordinate_labels
from drake_cable.model.model_fields import Reader, read_body, read_cable, read_operational_space
from drake_cable.model.multibody_file import read_multibody
from drake_cable.model.schema import (
    WORLD,
    Attachment,
    BodyFrame,
    BodySpec,
    CableSpec,
    OperationalPointSpec,
    OperationalSpaceSpec,
    RobotSpec,
)

TOP_FIELDS = ("name", "description", "bodies", "multibody", "cables", "operational_space")
#: Consecutive attachments closer than this [m] coincide (a zero-length segment).
COINCIDENCE_TOLERANCE = 1e-12
#: Most bodies and cables of one model (and MAX_ROUTE attachments per route, model_fields) (far above any real robot;
#: they bound the work of building a model from a file of at most 1 MiB).
MAX_BODIES = 1000
MAX_CABLES = 1000


def _check_tree(file: str, bodies: list[BodySpec], paths: list[str]) -> None:
    """Unique names, known parents, and a parent relation that is a tree rooted at the world."""
    names: dict[str, int] = {}
    for i, b in enumerate(bodies):
        if b.name in names:
            raise ModelError(
                file, f"{paths[i]}.name", f"duplicate body name {b.name!r} (also {paths[names[b.name]]})"
            )
        names[b.name] = i
    for i, b in enumerate(bodies):
        if b.joint.parent != WORLD and b.joint.parent not in names:
            raise ModelError(
                file,
                f"{paths[i]}.joint.parent",
                f"unknown parent body {b.joint.parent!r} (known: {WORLD}, {', '.join(names)})",
            )
    for i, b in enumerate(bodies):
        seen = [b.name]
        parent = b.joint.parent
        while parent != WORLD:
            if parent in seen:
                cycle = " -> ".join(seen + [parent])
                raise ModelError(file, f"{paths[i]}.joint.parent", f"the joint tree has a cycle: {cycle}")
            seen.append(parent)
            parent = bodies[names[parent]].joint.parent


def _known(body_names, frames) -> str:
    return ", ".join(list(body_names) + [f for f in frames if f not in body_names])


def _resolve_attachment(file, path, a: Attachment, body_names, frames) -> Attachment:
    if a.kind != "body":
        return a
    found = resolve_frame(a.body, body_names, frames)
    if found is None:
        raise ModelError(
            file, f"{path}.body", f"unknown body {a.body!r} (known: {_known(body_names, frames)})"
        )
    body, R, p = found
    if R is None:
        return a
    point = R @ a.point + p
    return Attachment("world", point) if body == WORLD else Attachment("body", point, body=body)


def _same_point(a: Attachment, b: Attachment) -> bool:
    if a.kind == "pulley" or a.kind != b.kind or a.body != b.body:
        return False
    return bool(np.all(np.abs(a.point - b.point) <= COINCIDENCE_TOLERANCE))


def _resolve_cable(file: str, path: str, cable: CableSpec, body_names, frames) -> CableSpec:
    route = tuple(
        _resolve_attachment(file, f"{path}.route[{j}]", a, body_names, frames)
        for j, a in enumerate(cable.route)
    )
    if route[0].kind == "pulley" and route[1].kind != "body":
        raise ModelError(
            file, f"{path}.route[1]", "the attachment after a swivel pulley must be a body point"
        )
    if all(a.kind != "body" for a in route):
        raise ModelError(file, f"{path}.route", "a cable must attach to at least one body")
    for j in range(1, len(route)):
        if _same_point(route[j - 1], route[j]):
            where = "the world" if route[j].kind == "world" else f"body {route[j].body!r}"
            raise ModelError(
                file,
                f"{path}.route[{j}]",
                f"cable {cable.name!r}: route[{j - 1}] and route[{j}] are the same point of {where} "
                f"({route[j].point.tolist()}): a zero-length segment",
            )
    return dataclasses.replace(cable, route=route)


def _resolve_point(file, path, point: OperationalPointSpec, body_names, frames):
    found = resolve_frame(point.body, body_names, frames)
    if found is None:
        raise ModelError(
            file, f"{path}.body", f"unknown body {point.body!r} (known: {_known(body_names, frames)})"
        )
    body, R, p = found
    if body == WORLD:
        raise ModelError(file, f"{path}.body", f"{point.body!r} is fixed to the world: it cannot move")
    if R is None:
        return point, None
    return OperationalPointSpec(body, R @ point.offset + p, point.axes), R


def _resolve_operational_space(
    file: str, op: OperationalSpaceSpec, body_names, frames
) -> OperationalSpaceSpec:
    if op.type == "points":
        points = tuple(
            _resolve_point(file, f"operational_space.points[{i}]", pt, body_names, frames)[0]
            for i, pt in enumerate(op.points)
        )
        first = points[0]
        return dataclasses.replace(op, body=first.body, offset=first.offset, points=points)
    point, rotation = _resolve_point(
        file, "operational_space", OperationalPointSpec(op.body, op.offset, op.axes), body_names, frames
    )
    points = (point,) if op.points else ()
    return dataclasses.replace(op, body=point.body, offset=point.offset, points=points, rotation=rotation)


def parse_spec(data: Any, source: str = "<string>") -> RobotSpec:
    """Validate already-parsed YAML data and return a :class:`RobotSpec`.

    ``source`` names the file in errors; relative ``multibody.file`` paths are relative to its
    folder (to the working directory for ``"<string>"``).
    """
    if data is None:
        raise ModelError(
            source,
            "",
            "the model file is empty (expected a mapping: name, bodies, cables, operational_space)",
        )
    r = Reader(source, "", data, TOP_FIELDS)
    name = r.name()
    description = r.get("description", "")
    if not isinstance(description, str):
        r.fail("description", "expected a string")
    frames: dict[str, BodyFrame] = {}
    if r.has("multibody"):
        if r.has("bodies"):
            r.fail("bodies", "give either bodies or multibody (the bodies of a parsed file), not both")
        bodies, paths, frames = read_multibody(source, "multibody", r.get("multibody"))
    else:
        items = r.sequence("bodies", min_length=1)
        if len(items) > MAX_BODIES:
            r.fail("bodies", f"{len(items)} bodies is more than the {MAX_BODIES} a model may have")
        paths = [f"bodies[{i}]" for i in range(len(items))]
        bodies = [read_body(source, path, item) for path, item in zip(paths, items)]
    _check_tree(source, bodies, paths)
    bodies, frames = merge_fixed_bodies(source, bodies, paths, frames)
    if not bodies:
        r.fail("multibody" if r.has("multibody") else "bodies", "every body is fixed: the robot cannot move")
    body_names = {b.name: i for i, b in enumerate(bodies)}
    items = r.sequence("cables") if r.has("cables") else []
    if len(items) > MAX_CABLES:
        r.fail("cables", f"{len(items)} cables is more than the {MAX_CABLES} a model may have")
    cables = []
    cable_names: dict[str, int] = {}
    for i, item in enumerate(items):
        cable = read_cable(source, f"cables[{i}]", item)
        if cable.name in cable_names:
            raise ModelError(
                source,
                f"cables[{i}].name",
                f"duplicate cable name {cable.name!r} (also cables[{cable_names[cable.name]}])",
            )
        cable_names[cable.name] = i
        cables.append(_resolve_cable(source, f"cables[{i}]", cable, body_names, frames))
    if not cables:
        free = [
            f"{b.name}.{c}" for b in bodies if not b.joint.actuated for c in coordinate_labels(b.joint.type)
        ]
        if free:
            r.fail(
                "cables",
                "a robot without cables must have every joint directly actuated "
                f"(not actuated: {', '.join(free)}); add cables or set actuated: true",
            )
    op = read_operational_space(source, r.get("operational_space"))
    op = _resolve_operational_space(source, op, body_names, frames)
    return RobotSpec(
        name=name,
        description=description,
        bodies=tuple(bodies),
        cables=tuple(cables),
        operational_space=op,
        source=source,
        body_index=body_names,
        frames=frames,
    )


def load_spec(path: str | Path) -> RobotSpec:
    """Read and validate a model file (at most 1 MiB of UTF-8 YAML, read under the limits of
    :mod:`drake_cable.files.safe_yaml`). Raises :class:`ModelError` on any problem."""
    return parse_spec(read_yaml(path, what="model file", error=ModelError), str(Path(path)))


def parse_spec_text(text: str, source: str = "<string>") -> RobotSpec:
    """Parse (under the limits of :mod:`drake_cable.files.safe_yaml`) and validate model-file
    YAML text."""
    return parse_spec(load_yaml(text, source, error=ModelError), source)
