"""CASPR's ``*_operational_spaces.xml`` (``<operational_spaces>`` of ``<operational_set id=...>``)
→ the format's ``operational_space``.

The set used is ``--op-set`` if given, else the root's ``default_operational_set``; a file
that names none (24 of CASPR's 34 public models) gets the importer's rule instead
(:mod:`drake_cable.model.caspr.folder_import`). One element of the set maps as follows
(``<link>`` k → ``body``, ``<offset>`` → ``offset``, from the joint point in the link frame):

* ``position`` → ``position`` with ``axes`` = ``active_axes``;
* ``pose_euler_xyz`` → ``pose``: the x, y, z of ``active_axes`` → ``axes``, a, b, g →
  ``angles`` roll, pitch, yaw (CASPR extracts R = Rz(g)·Ry(b)·Rx(a), the format's
  convention); only angles → ``orientation``, only axes → ``position``;
* ``orientation_euler_xyz`` → ``orientation`` with those angles; CASPR reports them as
  intrinsic x-y-z angles, the format as roll-pitch-yaw (recorded: the Jacobian rows are the
  same world angular velocities, the reported numbers differ);
* several ``position`` elements → ``points``; other mixtures are refused.

The format orders the selected axes x, y, z then roll, pitch, yaw; another order in
``active_axes`` is recorded. Nothing here touches Drake.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from drake_cable.model.caspr.bodies import Links
from drake_cable.model.caspr.xml_node import XmlNode

_ANGLE_OF = {"a": "roll", "b": "pitch", "g": "yaw"}
_ALLOWED = {"position": "xyz", "pose_euler_xyz": "xyzabg", "orientation_euler_xyz": "abg"}


@dataclass
class OperationalSet:
    """The imported operational space (None: the file gives none, the importer's rule applies).

    Attributes:
        set_id: the chosen set's id ("" when none); path: its element path.
        space: the ``operational_space`` entry, or None. available: every set id of the file.
        choices: what the importer decided.
    """

    set_id: str = ""
    path: str = ""
    space: dict | None = None
    available: list[str] = field(default_factory=list)
    choices: list[str] = field(default_factory=list)


def _link(node: XmlNode, links: Links) -> str:
    link = node.child("link")
    text = link.text()
    if not text.isdigit() or not 1 <= int(text) <= len(links.bodies):
        link.fail(
            f"expected a moving link 1..{len(links.bodies)}, got {text!r} (link 0, the base, cannot move)"
        )
    return links.name_of(int(text))


def _axes(node: XmlNode, choices: list[str]) -> str:
    axes_node = node.child("axes")
    text = axes_node.attribute("active_axes")
    allowed = _ALLOWED[node.tag]
    if not text or any(c not in allowed for c in text) or len(set(text)) != len(text):
        axes_node.fail(
            f"expected a non-repeating, non-empty subset of {allowed!r}, got {text!r}", "active_axes"
        )
    canonical = "".join(c for c in allowed if c in text)
    if canonical != text:
        choices.append(
            f"{axes_node.path}: active_axes {text!r} reordered to {canonical!r} (the format's row order)"
        )
    return canonical


def _space(node: XmlNode, links: Links, choices: list[str]) -> dict:
    body = _link(node, links)
    axes = _axes(node, choices)
    points = "".join(c for c in axes if c in "xyz")
    angles = [_ANGLE_OF[c] for c in axes if c in "abg"]
    if node.tag == "orientation_euler_xyz":
        choices.append(
            f"{node.path}: orientation_euler_xyz → orientation; the angles are reported as roll-pitch-yaw "
            "(CASPR: intrinsic x-y-z); the Jacobian rows (world angular velocity) are the same"
        )
        return {"type": "orientation", "body": body, "angles": angles}
    offset = node.child_vector("offset").tolist()
    if points and angles:
        return {"type": "pose", "body": body, "offset": offset, "axes": points, "angles": angles}
    if angles:
        choices.append(
            f"{node.path}: pose_euler_xyz with angles only → orientation (its offset does not matter)"
        )
        return {"type": "orientation", "body": body, "angles": angles}
    if node.tag == "pose_euler_xyz":
        choices.append(f"{node.path}: pose_euler_xyz with positions only → position")
    return {"type": "position", "body": body, "offset": offset, "axes": points}


def read_operational_set(root: XmlNode | None, links: Links, requested: str | None = None) -> OperationalSet:
    """The chosen operational space of an operational-spaces file (root ``<operational_spaces>``;
    None: the model has no such file)."""
    result = OperationalSet()
    if root is None:  # the caller refuses --op-set without a file
        return result
    sets = root.children("operational_set")
    ids = [s.attribute("id") for s in sets]
    result.available = ids
    for i, set_id in enumerate(ids):
        if set_id in ids[:i]:
            sets[i].fail(f"duplicate operational set id {set_id!r}", "id")
        sets[i].path = f"operational_set[@id='{set_id}']"
    listing = ", ".join(ids) or "none"
    if requested is not None:
        if requested not in ids:
            root.fail(f"no operational set {requested!r} (sets: {listing})")
        chosen = sets[ids.index(requested)]
        result.choices.append(f"operational set {requested!r} chosen with --op-set")
    else:
        default = root.attribute("default_operational_set", "")
        if not default:
            return result
        if default not in ids:
            root.fail(
                f"default operational set {default!r} is not in the file (sets: {listing})",
                "default_operational_set",
            )
        chosen = sets[ids.index(default)]
        result.choices.append(f"operational set {default!r}: the file's default_operational_set")
    result.set_id, result.path = chosen.attribute("id"), chosen.path
    items = chosen.children()
    for item in items:
        if item.tag not in _ALLOWED:
            item.fail(f"unknown operational space <{item.tag}> (known: {', '.join(_ALLOWED)})")
    if not items:
        chosen.fail("an empty operational set")
    if len(items) == 1:
        result.space = _space(items[0], links, result.choices)
        return result
    if any(item.tag != "position" for item in items):
        chosen.fail(
            "several operational spaces in one set can only be imported when all are <position> "
            "(the format stacks points; a pose or orientation cannot be stacked with others)"
        )
    points = [_space(item, links, result.choices) for item in items]
    result.space = {
        "type": "points",
        "points": [{k: p[k] for k in ("body", "offset", "axes")} for p in points],
    }
    result.choices.append(f"{chosen.path}: {len(items)} position elements → one points space")
    return result
