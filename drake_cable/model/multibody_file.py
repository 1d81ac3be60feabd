"""Bodies and joints from a URDF, SDFormat or MJCF file parsed by Drake's ``Parser``.

The model file's ``multibody`` field names the file; its bodies and joints become
:class:`~drake_cable.model.schema.BodySpec` entries (in Drake's body order) while cables,
actuation and the operational space stay in the YAML, naming the parsed bodies, frames and
joints. Conversion (documented in ``models/README.md``):

* a revolute or prismatic joint becomes ``revolute``/``prismatic`` with the parsed axis; the
  joint frame's rotation and location are the parsed joint's parent-side frame in the parent
  link; the body frame is the joint's child-side frame (the link frame for URDF; where the two
  differ, the mass properties are re-expressed and the link frame stays a named frame);
* Drake's ``planar`` and ``universal`` joints become ``planar_xy`` and ``universal_xy``
  (their velocities are the coordinates' rates);
* weld joints become ``fixed`` bodies, merged into their hosts
  (:mod:`drake_cable.model.fixed_bodies`);
* any other joint (ball, quaternion or rpy floating, screw) is refused, naming the joint and
  the alternative, unless ``multibody.joints.NAME.type`` replaces it by a format type;
* a body without a joint (Drake would make it free) is refused;
* mass, centre of mass and inertia about the centre of mass are the parsed ones; joint
  damping, friction, limits on velocity/effort and all geometry are ignored; the parsed
  position limits become the user limits q_min/q_max (data for the avoidance only).

Relative paths are relative to the model file; ``package://drake/...`` resolves inside the
pydrake wheel; ``package://drake_models/...`` (downloaded on first use) is refused, and the
package is removed from the parser's package map so that nothing can download. Before and
while Drake parses it the file is screened (:mod:`drake_cable.model.multibody_screen`: the
limits of every XML input, no ``<include>``, numbers that are numbers, Drake's warnings about
replaced mass properties as errors). Geometry (meshes) is never loaded: the plant has no scene
graph. The parsed masses, centres of mass and inertias must lie in the ranges of the model
format (:mod:`drake_cable.model.model_fields`); the parsed joints are read as the format's,
and a parsed value out of range names the file and the joint.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drake_cable.errors import ModelError
from drake_cable.files.text import describe
from drake_cable.model.joint_types import AXIS_TYPES, FIXED, refusal
from drake_cable.model.model_fields import INERTIA_MAX, LENGTH_MAX, MASS_MAX, Reader, read_joint, read_segment
from drake_cable.model.multibody_screen import add_models, screen_file
from drake_cable.model.schema import WORLD, BodyFrame, BodySpec

FIELDS = ("file", "model_instance", "joints", "segments")
JOINT_OVERRIDES = ("type", "axis", "q_initial", "q_min", "q_max", "actuated", "effort_min", "effort_max")
#: Drake joint type → the format type of the same coordinates (v = q̇).
DRAKE_JOINT_TYPES = {
    "revolute": "revolute",
    "prismatic": "prismatic",
    "planar": "planar_xy",
    "universal": "universal_xy",
}
_DOWNLOADED = "package://drake_models"


def _parse(r: Reader, file: str) -> tuple[MultibodyPlant, list]:
    url = r.string("file")
    if url.startswith(_DOWNLOADED):
        r.fail(
            "file", f"{url}: {_DOWNLOADED}/... is downloaded on first use; ship the file and give its path"
        )
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    packages = parser.package_map()
    if packages.Contains("drake_models"):
        packages.Remove("drake_models")
    if url.startswith("package://"):
        try:
            path = Path(packages.ResolveUrl(url))
        except Exception as exc:  # noqa: BLE001 - Drake's RuntimeError for an unknown package or file
            r.fail("file", f"cannot resolve {url}: {describe(' '.join(str(exc).split()))}")
        source = {"url": url}
    else:
        path = Path(url)
        if not path.is_absolute():
            path = (Path.cwd() if file == "<string>" else Path(file).resolve().parent) / path
        source = {"file_name": str(path)}
    if not path.is_file():
        r.fail("file", f"no such file {path}")
    reason = screen_file(path)  # the limits of every XML input, includes, numbers
    if reason is None:
        instances, reason = add_models(parser, source)
    if reason is not None:
        r.fail("file", f"{path}: {reason}")
    return plant, instances


def _instance(r: Reader, plant: MultibodyPlant, instances: list):
    names = [plant.GetModelInstanceName(m) for m in instances]
    if r.has("model_instance"):
        wanted = r.string("model_instance")
        if wanted not in names:
            r.fail("model_instance", f"no model {wanted!r} in the file (models: {', '.join(names)})")
        return instances[names.index(wanted)]
    if len(instances) != 1:
        r.fail("model_instance", f"the file holds {len(names)} models ({', '.join(names)}): choose one")
    return instances[0]


def _mass_properties(r: Reader, body, R_MC: np.ndarray, p_MC: np.ndarray):
    """(mass, com, central inertia) of a parsed body, expressed in the frame M (X_MC given),
    within the ranges of the model format."""
    inertia = body.default_spatial_inertia()
    mass = float(inertia.get_mass())
    if not 0.0 <= mass <= MASS_MAX:  # also NaN
        r.fail("file", f"body {body.name()!r}: mass {describe(mass)} kg is not in [0, {MASS_MAX:g}]")
    if mass == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = np.asarray(inertia.get_com(), dtype=float)
    if not np.all(np.abs(com) <= LENGTH_MAX):
        r.fail("file", f"body {body.name()!r}: centre of mass {com.tolist()} is not within ±{LENGTH_MAX:g} m")
    central = inertia.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()
    if not np.all(np.abs(central) <= INERTIA_MAX):
        r.fail(
            "file",
            f"body {body.name()!r}: inertia entries must be within ±{INERTIA_MAX:g} kg·m², got {central.tolist()}",
        )
    return mass, R_MC @ com + p_MC, R_MC @ central @ R_MC.T


def _joint_data(r: Reader, override: Reader, joint, where: str) -> dict:
    """The YAML form of one parsed joint, with the user's overrides (for ``read_joint``)."""
    drake_type = joint.type_name()
    if override.has("type"):
        jtype = override.string("type")
    elif drake_type == "weld":
        jtype = FIXED
    elif drake_type in DRAKE_JOINT_TYPES:
        jtype = DRAKE_JOINT_TYPES[drake_type]
    else:
        why = refusal(drake_type) or f"Drake's {drake_type} joint has no equivalent in the format"
        r.fail(
            "file",
            f"joint {joint.name()!r} ({drake_type}, {joint.parent_body().name()} -> "
            f"{joint.child_body().name()}): {why}; replace it in the file, or set {where}.type",
        )
    data: dict[str, Any] = {"type": jtype}
    if jtype in AXIS_TYPES:
        if override.has("axis"):
            data["axis"] = override.get("axis")
        elif drake_type == "revolute":
            data["axis"] = joint.revolute_axis().tolist()
        elif drake_type == "prismatic":
            data["axis"] = joint.translation_axis().tolist()
    if not override.has("type") and drake_type != "weld":
        data["q_initial"] = joint.default_positions().tolist()
        data["q_min"] = joint.position_lower_limits().tolist()
        data["q_max"] = joint.position_upper_limits().tolist()
    for key in JOINT_OVERRIDES:
        if key not in ("type", "axis") and override.has(key):
            data[key] = override.get(key)
    return data


def read_multibody(file: str, path: str, data: Any) -> tuple[list[BodySpec], list[str], dict[str, BodyFrame]]:
    """(bodies, their field paths, named frames) of the ``multibody`` field (module docstring)."""
    r = Reader(file, path, data, FIELDS)
    plant, instances = _parse(r, file)
    instance = _instance(r, plant, instances)
    world = plant.world_body()
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(instance)]
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(instance)]
    joint_of = {j.child_body().index(): j for j in joints}
    overrides = r.get("joints", {})
    if not isinstance(overrides, dict):
        r.fail("joints", f"expected a mapping of joint names, got {type(overrides).__name__}")
    for name in overrides:
        if name not in {j.name() for j in joints}:
            r.fail(
                f"joints.{name}",
                f"no joint {name!r} in the file (joints: {', '.join(j.name() for j in joints)})",
            )
    # all actuators: before Finalize the per-model list is empty
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    effort = {a.joint().index(): a.effort_limit() for a in actuators}
    known = {b.index() for b in bodies} | {world.index()}
    parsed = []  # (body, joint, field path, YAML joint data, X_MC: link frame C in body frame M)
    for body in bodies:
        joint = joint_of.get(body.index())
        if joint is None:
            r.fail(
                "file",
                f"body {body.name()!r} has no joint (Drake would make it a free body, whose velocities are "
                "not the rates of its coordinates); give it a joint in the file, e.g. a fixed joint to the world",
            )
        if joint.parent_body().index() not in known:
            r.fail(
                "file",
                f"joint {joint.name()!r}: its parent {joint.parent_body().name()!r} is in another model",
            )
        where = f"{path}.joints.{joint.name()}"
        override = Reader(file, where, overrides.get(joint.name(), {}) or {}, JOINT_OVERRIDES)
        jdata = _joint_data(r, override, joint, where)
        limit = effort.get(joint.index(), math.inf)
        if override.boolean("actuated", False) and math.isfinite(limit):
            jdata.setdefault("effort_min", [-limit] * joint.num_velocities())
            jdata.setdefault("effort_max", [limit] * joint.num_velocities())
        X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
        # a moving body's frame is the joint's child frame M; a fixed body keeps its link frame
        X_MC = RigidTransform() if jdata["type"] == FIXED else X_CM.inverse()
        parsed.append((body, joint, where, jdata, X_MC))
    link_in_body = {body.name(): X_MC for body, _, _, _, X_MC in parsed}
    specs, paths, frames = [], [], {}
    for body, joint, where, jdata, X_MC in parsed:
        X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()  # in the parent's link frame
        if jdata["type"] == FIXED:  # X_PC = X_PF·X_FM·X_MC
            X_FM = joint.X_FM() if joint.type_name() == "weld" else RigidTransform()
            X_PF = X_PF.multiply(X_FM).multiply(joint.frame_on_child().GetFixedPoseInBodyFrame().inverse())
        parent = WORLD if joint.parent_body().index() == world.index() else joint.parent_body().name()
        if parent != WORLD:  # re-express in the parent's body frame
            X_PF = link_in_body[parent].multiply(X_PF)
        jdata["parent"] = parent
        jdata["location"] = X_PF.translation().tolist()
        jdata["rotation"] = {"matrix": X_PF.rotation().matrix().tolist()}
        try:
            spec_joint = dataclasses.replace(read_joint(file, where, jdata), name=joint.name())
        except ModelError as exc:
            key = exc.field.rsplit(".", 1)[-1]
            if key in (overrides.get(joint.name(), {}) or {}):
                raise  # the user's own override is wrong
            r.fail("file", f"joint {joint.name()!r} as parsed: {key}: {exc.reason}")
        identity = np.array_equal(X_MC.GetAsMatrix34(), np.eye(3, 4))
        R_MC = np.eye(3) if identity else X_MC.rotation().matrix()
        p_MC = np.zeros(3) if identity else X_MC.translation()
        if not identity:
            frames[body.name()] = BodyFrame(body.name(), R_MC, p_MC)
        mass, com, inertia = _mass_properties(r, body, R_MC, p_MC)
        specs.append(BodySpec(body.name(), mass, com, inertia, None, spec_joint))
        paths.append(f"{path}.file[{body.name()}]")
    joint_frames = {f.index() for j in joints for f in (j.frame_on_parent(), j.frame_on_child())}
    names = {b.name() for b in bodies}
    for index in plant.GetFrameIndices(instance):
        frame = plant.get_frame(index)
        name = frame.name()
        if index in joint_frames or name in names or name.startswith("__") or not name:
            continue
        X_Cf = frame.GetFixedPoseInBodyFrame()
        host = frame.body().name()
        R, p = X_Cf.rotation().matrix(), X_Cf.translation()
        if host in frames:  # the link frame C sits in the body frame M
            link = frames[host]
            R, p = link.rotation @ R, link.rotation @ p + link.location
        frames[name] = BodyFrame(host if frame.body().index() != world.index() else WORLD, R, p)
    segments = r.get("segments", {})
    if not isinstance(segments, dict):
        r.fail("segments", f"expected a mapping of body names, got {type(segments).__name__}")
    index_of = {s.name: i for i, s in enumerate(specs)}
    for name in segments:
        where = f"segments.{name}"
        host, R, p = name, None, None
        if name in frames:
            host, R, p = frames[name].body, frames[name].rotation, frames[name].location
        if host not in index_of:
            r.fail(where, f"no body or frame {name!r} in the file (bodies: {', '.join(index_of)})")
        segment = read_segment(Reader(file, path, {where: segments[name]}, (where,)), where)
        if R is not None:
            segment = segment @ R.T + p
        if specs[index_of[host]].segment is not None:
            r.fail(where, f"body {host!r} already has a segment (one per body)")
        specs[index_of[host]] = dataclasses.replace(specs[index_of[host]], segment=segment)
    return specs, paths, frames
