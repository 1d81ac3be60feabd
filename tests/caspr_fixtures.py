"""Small CASPR model folders written by the tests (our own XML, in CASPR's layout).

``link(...)``, ``cable(...)``, ``position(...)`` etc. return XML fragments; ``write_model``
wraps them in the three files of a model folder. Defaults give a valid, loadable robot.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: Where the CASPR reference data lives on this machine (the default of the variable).
DEFAULT_REFERENCE = Path("/work/shared/reference/caspr_models")


def caspr_reference() -> Path:
    """CASPR's reference folder: ``$DRAKE_CABLE_CASPR_LIBRARY`` if set (which must exist: the
    test fails otherwise), else :data:`DEFAULT_REFERENCE` (the test is skipped, with the reason
    in the summary, when it is missing, as in a clone away from this machine)."""
    given = os.environ.get("DRAKE_CABLE_CASPR_LIBRARY")
    if given:
        path = Path(given)
        if not (path / "library" / "models").is_dir():
            pytest.fail(f"DRAKE_CABLE_CASPR_LIBRARY={given} holds no CASPR library (library/models)")
        return path
    if not (DEFAULT_REFERENCE / "library" / "models").is_dir():
        pytest.skip(
            f"CASPR's XML library is not at {DEFAULT_REFERENCE}: set DRAKE_CABLE_CASPR_LIBRARY to a "
            "folder holding BMArm/, SpiderBot_UR3/, FASTKIT_Planar/ and library/ (CASPR's data/model_config)"
        )
    return DEFAULT_REFERENCE


def vec(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def link(
    num: int,
    joint_type: str = "R_X",
    *,
    name: str | None = None,
    q_initial=None,
    q_min=None,
    q_max=None,
    parent: int = 0,
    location=(0, 0, 0),
    mass: float = 1.0,
    com=(0, 0.1, 0),
    inertia=(0.1, 0.1, 0.1, 0, 0, 0),
    ref: str = "com",
    end=(0, 0.3, 0),
    extra: str = "",
) -> str:
    attrs = f'type="{joint_type}"'
    for key, value in (("q_initial", q_initial), ("q_min", q_min), ("q_max", q_max)):
        if value is not None:
            attrs += f' {key}="{value if isinstance(value, str) else vec(value)}"'
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return f"""
    <link_rigid num="{num}" name="{name or f"Link {num}"}">
      <joint {attrs} {extra}/>
      <physical>
        <mass>{mass}</mass>
        <com_location>{vec(com)}</com_location>
        <end_location>{vec(end)}</end_location>
        <inertia ref="{ref}">
          <Ixx>{ixx}</Ixx><Iyy>{iyy}</Iyy><Izz>{izz}</Izz><Ixy>{ixy}</Ixy><Ixz>{ixz}</Ixz><Iyz>{iyz}</Iyz>
        </inertia>
      </physical>
      <parent><num>{parent}</num><location>{vec(location)}</location></parent>
    </link_rigid>"""


def point(link_num: int, location) -> str:
    return f"<attachment><link>{link_num}</link><location>{vec(location)}</location></attachment>"


def pulley(fixed, entry, radius: float) -> str:
    return (
        f"<base_rotating_pulley><fixed_location>{vec(fixed)}</fixed_location>"
        f"<pulley_radius>{radius}</pulley_radius><cable_entry_vector>{vec(entry)}</cable_entry_vector>"
        "</base_rotating_pulley>"
    )


def cable(
    name: str,
    attachments: list[str],
    *,
    f_min="1",
    f_max="100",
    ref="joint",
    tag="cable_ideal",
    properties=None,
) -> str:
    if properties is None:
        properties = ""
        if f_min is not None:
            properties += f"<force_min>{f_min}</force_min>"
        if f_max is not None:
            properties += f"<force_max>{f_max}</force_max>"
    return (
        f'<{tag} name="{name}" attachment_reference="{ref}"><properties>{properties}</properties>'
        f"<attachments>{''.join(attachments)}</attachments></{tag}>"
    )


def cable_set(set_id: str, cables: list[str]) -> str:
    return f'<cable_set id="{set_id}">{"".join(cables)}</cable_set>'


def position(link_num: int, offset=(0, 0, 0), axes="xyz", tag="position") -> str:
    offset_xml = "" if tag == "orientation_euler_xyz" else f"<offset>{vec(offset)}</offset>"
    return f'<{tag} marker_id="1" name="op"><link>{link_num}</link>{offset_xml}<axes active_axes="{axes}"/></{tag}>'


def op_set(set_id: str, spaces: list[str]) -> str:
    return f'<operational_set id="{set_id}">{"".join(spaces)}</operational_set>'


def four_cables(link_num: int = 1, *, radius: float = 0.5, height: float = 0.3) -> list[str]:
    """Four ideal cables from the world around the origin to points of ``link_num``."""
    corners = [(radius, 0, height), (-radius, 0, height), (0, radius, -height), (0, -radius, -height)]
    return [
        cable(f"cable {i + 1}", [point(0, c), point(link_num, (0.05 * c[0], 0.2, 0.05 * c[1]))])
        for i, c in enumerate(corners)
    ]


def write_model(
    folder: Path,
    links: list[str],
    sets: list[str] | None = None,
    op_sets: list[str] | None = None,
    *,
    default_cable_set: str | None = "main",
    default_op_set: str | None = "",
    prefix: str = "Toy",
    op_file: bool = True,
) -> Path:
    """Write ``folder/<prefix>_{bodies,cables,operational_spaces}.xml`` and return the folder."""
    folder.mkdir(parents=True, exist_ok=True)
    sets = [cable_set("main", four_cables())] if sets is None else sets
    head = '<?xml version="1.0" encoding="utf-8"?>\n'
    (folder / f"{prefix}_bodies.xml").write_text(
        head + '<!DOCTYPE bodies_system SYSTEM "../templates/bodies.dtd">\n'
        f"<bodies_system><links>{''.join(links)}</links></bodies_system>\n"
    )
    default = "" if default_cable_set is None else f' default_cable_set="{default_cable_set}"'
    (folder / f"{prefix}_cables.xml").write_text(head + f"<cables{default}>{''.join(sets)}</cables>\n")
    if op_file:
        op_default = "" if default_op_set is None else f' default_operational_set="{default_op_set}"'
        (folder / f"{prefix}_operational_spaces.xml").write_text(
            head + f"<operational_spaces{op_default}>{''.join(op_sets or [])}</operational_spaces>\n"
        )
    return folder
