"""CASPR's ``*_cables.xml`` (``<cables>`` of ``<cable_set id=...>``) → the format's ``cables``.

The set used is ``--cable-set`` if given, else the root's ``default_cable_set`` (a file with
no default and a single set uses that set). Every cable of the set must be expressible:

* ``cable_ideal`` → a cable named after its ``name``; ``<properties>``: ``force_min`` →
  ``f_min``, ``force_max`` → ``f_max`` [N] (missing: 0 and ∞, recorded), ``diameter`` ignored
  (the format's cables are lines);
* ``<attachment>``: ``<link>`` 0 → ``world: location``; link k with the cable's
  ``attachment_reference="joint"`` → ``{body, point: location}``, with ``"com"`` →
  ``{body, point: com_location + location}`` (CASPR's rule; on link 0 the location is a world
  point either way);
* ``<base_rotating_pulley>`` (first attachment only): ``fixed_location``, ``cable_entry_vector``,
  ``pulley_radius`` → ``pulley: {point, axis, radius}``.

Refused, naming the element, with the sets of the file that import: the spring and
variable-stiffness cables (``cable_linear_spring``, ``cable_passive_linear_spring``,
``cable_vsd_*``: not ideal cables) and ``screw_base_rotating_pulley`` (its exit point travels
along the winch). Nothing here touches Drake.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_cable.model.caspr.bodies import Links
from drake_cable.model.caspr.names import renamed, unique_identifiers
from drake_cable.model.caspr.xml_node import XmlNode

IDEAL_CABLE = "cable_ideal"
#: Cable types of CASPR that are not ideal cables, and what they are.
NON_IDEAL_CABLES = {
    "cable_linear_spring": "a cable in series with a linear spring",
    "cable_passive_linear_spring": "a passive linear spring (no actuator)",
    "cable_vsd_polynomial": "a variable-stiffness cable (polynomial force-deformation)",
    "cable_vsd_flexure_linear": "a variable-stiffness cable (linear flexure)",
    "cable_vsd_torsion_spring": "a variable-stiffness cable (torsion springs)",
}
POINT = "attachment"
PULLEY = "base_rotating_pulley"
SCREW_PULLEY = "screw_base_rotating_pulley"


@dataclass
class CableSet:
    """The imported cables of one set.

    Attributes:
        set_id: the set's ``id``; path: its element path. cables: the ``cables`` entries.
        cable_paths: the element path of each cable. choices: what the importer decided.
        available: every set of the file. importable: the sets without refused cables.
    """

    set_id: str
    path: str
    cables: list[dict] = field(default_factory=list)
    cable_paths: list[str] = field(default_factory=list)
    choices: list[str] = field(default_factory=list)
    available: list[str] = field(default_factory=list)
    importable: list[str] = field(default_factory=list)


def _set_fault(node: XmlNode) -> tuple[XmlNode, str] | None:
    """The first element of a cable set that the format cannot express, and why."""
    for cable in node.children():
        if cable.tag in NON_IDEAL_CABLES:
            return cable, f"<{cable.tag}> is {NON_IDEAL_CABLES[cable.tag]}, not an ideal cable"
        if cable.tag != IDEAL_CABLE:
            return (
                cable,
                f"unknown cable type <{cable.tag}> (known: {IDEAL_CABLE}, {', '.join(NON_IDEAL_CABLES)})",
            )
        attachments = cable.optional_child("attachments")
        for a in attachments.children() if attachments else []:
            if a.tag == SCREW_PULLEY:
                return a, (
                    f"<{SCREW_PULLEY}> is a winch whose cable exit point travels along the drum as it "
                    "winds; the format's pulleys have a fixed entry point"
                )
            if a.tag not in (POINT, PULLEY):
                return a, f"unknown attachment <{a.tag}> (known: {POINT}, {PULLEY}, {SCREW_PULLEY})"
    return None


def _choose_set(
    root: XmlNode, requested: str | None, out_choices: list[str]
) -> tuple[XmlNode, list[XmlNode]]:
    sets = root.children("cable_set")
    ids = [s.attribute("id") for s in sets]
    for i, set_id in enumerate(ids):
        if set_id in ids[:i]:
            sets[i].fail(f"duplicate cable set id {set_id!r}", "id")
        sets[i].path = f"cable_set[@id='{set_id}']"
    listing = ", ".join(ids) or "none"
    if requested is not None:
        if requested not in ids:
            root.fail(f"no cable set {requested!r} (sets: {listing})")
        out_choices.append(f"cable set {requested!r} chosen with --cable-set")
        return sets[ids.index(requested)], sets
    default = root.attribute("default_cable_set", "")
    if default:
        if default not in ids:
            root.fail(
                f"default cable set {default!r} is not in the file (sets: {listing}); choose one with --cable-set",
                "default_cable_set",
            )
        out_choices.append(f"cable set {default!r}: the file's default_cable_set")
        return sets[ids.index(default)], sets
    if len(sets) == 1:
        out_choices.append(f"cable set {ids[0]!r}: the file names no default_cable_set and has only this set")
        return sets[0], sets
    root.fail(f"no default_cable_set: choose one with --cable-set (sets: {listing})", "default_cable_set")


def _bound(
    properties: XmlNode | None, tag: str, default: float, cable_path: str, choices: list[str]
) -> float:
    node = properties.optional_child(tag) if properties else None
    if node is None:
        choices.append(f"{cable_path}: no <{tag}>, {default:g} N used")
        return default
    return node.number(allow_inf=True)


def _attachment(node: XmlNode, reference: str, links: Links) -> dict:
    link = node.child("link")
    text = link.text()
    if not text.isdigit() or int(text) > len(links.bodies):
        link.fail(f"expected a link number 0..{len(links.bodies)}, got {text!r}")
    num = int(text)
    location = node.child_vector("location")
    if num == 0:
        return {"world": location.tolist()}
    point = links.coms[num - 1] + location if reference == "com" else location
    return {"body": links.name_of(num), "point": point.tolist()}


def _pulley(node: XmlNode) -> dict:
    radius = node.child_number("pulley_radius")
    if not radius > 0.0:
        node.child("pulley_radius").fail(f"the pulley radius must be positive, got {radius}")
    axis = node.child_vector("cable_entry_vector")
    if not np.linalg.norm(axis) > 0.0:
        node.child("cable_entry_vector").fail("the cable entry vector must not be zero")
    return {
        "pulley": {
            "point": node.child_vector("fixed_location").tolist(),
            "axis": axis.tolist(),
            "radius": radius,
        }
    }


def _read_cable(node: XmlNode, links: Links, choices: list[str]) -> dict:
    reference = node.attribute("attachment_reference")
    if reference not in ("joint", "com"):
        node.fail(f'expected "joint" or "com", got {reference!r}', "attachment_reference")
    properties = node.optional_child("properties")
    f_min = _bound(properties, "force_min", 0.0, node.path, choices)
    f_max = _bound(properties, "force_max", float("inf"), node.path, choices)
    if f_min < 0.0:
        properties.child("force_min").fail(f"cables only pull: force_min must be >= 0, got {f_min}")
    if f_min > f_max:
        properties.child("force_min").fail(f"force_min ({f_min}) exceeds force_max ({f_max})")
    attachments = node.child("attachments").children()
    if len(attachments) < 2:
        node.child("attachments").fail(f"a cable needs at least 2 attachments, got {len(attachments)}")
    route = []
    for i, a in enumerate(attachments):
        if a.tag == PULLEY:
            if i != 0:
                a.fail(f"<{PULLEY}> can only be a cable's first attachment")
            route.append(_pulley(a))
        else:
            route.append(_attachment(a, reference, links))
    if PULLEY == attachments[0].tag and "body" not in route[1]:
        attachments[1].fail(f"the attachment after a <{PULLEY}> must be on a moving link (link >= 1)")
    return {"name": node.attribute("name", ""), "f_min": f_min, "f_max": f_max, "route": route}


def read_cable_set(root: XmlNode, links: Links, requested: str | None = None) -> CableSet:
    """The cables of the chosen set of a cables file (root ``<cables>``), see the module docstring."""
    choices: list[str] = []
    chosen, sets = _choose_set(root, requested, choices)
    set_id = chosen.attribute("id")
    result = CableSet(set_id, chosen.path, choices=choices, available=[s.attribute("id") for s in sets])
    result.importable = [s.attribute("id") for s in sets if _set_fault(s) is None]
    fault = _set_fault(chosen)
    if fault is not None:
        node, why = fault
        others = [s for s in result.importable if s != set_id]
        hint = (
            f"cable sets of this file that import: {', '.join(others)} (--cable-set)"
            if others
            else "no cable set of this file imports"
        )
        node.fail(f"{why}: the model format has only ideal cables; {hint}")
    cables = chosen.children()
    result.cables = [_read_cable(c, links, choices) for c in cables]
    result.cable_paths = [c.path for c in cables]
    display = [c["name"] for c in result.cables]
    names = unique_identifiers(display, [f"cable_{i}" for i in range(1, len(cables) + 1)])
    for cable, name in zip(result.cables, names):
        cable["name"] = name
    changes = renamed(display, names)
    if changes:
        choices.append(f"cable names made identifiers: {', '.join(changes)}")
    if any(c.attribute("attachment_reference") == "com" for c in cables):
        choices.append(
            'attachment_reference="com" locations converted to body points: com_location + location'
        )
    if any(
        x.optional_child("properties") and x.child("properties").optional_child("diameter") for x in cables
    ):
        choices.append("cable <diameter> ignored (the format's cables are lines)")
    return result
