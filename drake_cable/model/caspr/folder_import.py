"""Import one CASPR model folder into a model file: ``drake-cable import caspr FOLDER``.

The folder holds one model's ``*_bodies.xml``, ``*_cables.xml`` and (optionally)
``*_operational_spaces.xml`` (trajectories are not imported). The three files are read safely
(:mod:`drake_cable.model.safe_xml`), converted (:mod:`~drake_cable.model.caspr.bodies`,
:mod:`~drake_cable.model.caspr.cables`, :mod:`~drake_cable.model.caspr.operational_spaces`),
written with a header that says where every section came from and lists every choice, and the
written text is loaded as a robot before the file is written: the model file loader is the
validator. Its errors are reported against the CASPR element they came from, so every refusal
is one :class:`~drake_cable.model.caspr.xml_node.CasprImportError` ``FILE: ELEMENT: reason``.

**Operational space when the model defines none** (no ``default_operational_set`` and no
``--op-set``): the end point (``end_location``) of the last link, which is a leaf of the tree
since children are numbered after their parents, with the world axes along which it moves
(the Jacobian rows that are not zero at ``q_initial`` or at :data:`PROBE_POSES` seeded poses);
if the point never moves, that link's orientation angles that move.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.model.caspr.bodies import Links, read_links
from drake_cable.model.caspr.cables import CableSet, read_cable_set
from drake_cable.model.caspr.model_text import model_text
from drake_cable.model.caspr.operational_spaces import OperationalSet, read_operational_set
from drake_cable.model.caspr.xml_node import CasprImportError, root_node
from drake_cable.model.loader import parse_spec, parse_spec_text
from drake_cable.model.robot import CableRobot
from drake_cable.model.safe_xml import read_xml

SUFFIXES = {"bodies": "_bodies.xml", "cables": "_cables.xml", "operational_spaces": "_operational_spaces.xml"}
#: Seeded poses (besides q_initial) at which the default operational point must move.
PROBE_POSES = 5
#: A Jacobian row with no entry above this is zero (the axis does not move).
MOVING_TOLERANCE = 1e-9


@dataclasses.dataclass
class ImportReport:
    """What one import did.

    Attributes:
        out: the written model file. name: the model's name (CASPR's file prefix).
        folder: the CASPR folder. files: role (bodies, cables, operational_spaces) → file.
        cable_set: the set used. operational_set: the set used ("" when the importer's rule chose).
        choices: every choice, one sentence each (also in the file's header).
        robot: the loaded robot (n, m, p, r, ...).
    """

    out: Path
    name: str
    folder: Path
    files: dict[str, Path]
    cable_set: str
    operational_set: str
    choices: list[str]
    robot: CableRobot


def find_model_files(folder: Path) -> dict[str, Path]:
    """The model's files in ``folder`` by role; the operational-spaces file may be missing."""
    if not folder.is_dir():
        raise CasprImportError(str(folder), "", "no such folder")
    files: dict[str, Path] = {}
    for role, suffix in SUFFIXES.items():
        found = sorted(p for p in folder.iterdir() if p.name.endswith(suffix) and p.is_file())
        if len(found) > 1:
            raise CasprImportError(
                str(folder),
                "",
                f"more than one *{suffix} ({', '.join(p.name for p in found)}): one model per folder",
            )
        if found:
            files[role] = found[0]
        elif role != "operational_spaces":
            raise CasprImportError(
                str(folder), "", f"no *{suffix} file (a CASPR model folder has *_bodies.xml and *_cables.xml)"
            )
    return files


def _read_root(path: Path, tag: str):
    """The root element of a CASPR file (safely read), which must be ``<tag>``."""
    try:
        return root_node(read_xml(path), str(path), tag)
    except CasprImportError:
        raise
    except ModelError as exc:  # the safe reader's refusals, as the importer's error type
        raise CasprImportError(exc.file, exc.field, exc.reason) from None


def _moving_rows(robot: CableRobot, seed: int = 0) -> np.ndarray:
    """Which operational rows move: max |J| over q_initial and seeded poses near it."""
    rng = np.random.default_rng(seed)
    poses = [robot.q_initial] + [
        np.clip(robot.q_initial + rng.uniform(-0.3, 0.3, robot.n), robot.q_min, robot.q_max)
        for _ in range(PROBE_POSES)
    ]
    size = np.zeros(robot.r)
    for q in poses:
        size = np.maximum(size, np.abs(robot.operational_jacobian(q)).max(axis=1))
    return size > MOVING_TOLERANCE


class _Origins:
    """Maps the imported model's fields back to the CASPR elements they came from."""

    def __init__(self, files: dict[str, Path], links: Links, cables: CableSet, op: OperationalSet):
        self.files, self.links, self.cables, self.op = files, links, cables, op

    def error(self, exc: ModelError) -> CasprImportError:
        field = exc.field
        reason = f"{exc.reason} [imported model: {field}]"
        match = re.match(r"^(bodies|cables)\[(\d+)\]", field)
        if match and match.group(1) == "bodies":
            return CasprImportError(str(self.files["bodies"]), self.links.paths[int(match.group(2))], reason)
        if match:
            return CasprImportError(
                str(self.files["cables"]), self.cables.cable_paths[int(match.group(2))], reason
            )
        if field.startswith("operational_space"):
            if self.op.path:
                return CasprImportError(str(self.files["operational_spaces"]), self.op.path, reason)
            return CasprImportError(
                str(self.files["bodies"]),
                self.links.paths[-1],
                f"{reason} (the importer's default operational space)",
            )
        if field.startswith("cables"):
            return CasprImportError(str(self.files["cables"]), self.cables.path, reason)
        names = [
            f"{b['name']} = {p}"
            for b, p in zip(self.links.bodies, self.links.paths)
            if b["name"] in exc.reason
        ]
        where = f" ({'; '.join(names)})" if names else ""
        return CasprImportError(
            str(self.files["bodies"]), "links", f"{exc.reason}{where} [imported model: {field or 'bodies'}]"
        )

    def build(self, data_or_text, source: str) -> CableRobot:
        """Validate and build (the model file loader, then Drake); errors as CASPR elements."""
        try:
            if isinstance(data_or_text, str):
                spec = parse_spec_text(data_or_text, source)
            else:
                spec = parse_spec(data_or_text, source)
            return CableRobot(spec)
        except CasprImportError:
            raise
        except ModelError as exc:
            raise self.error(exc) from None
        except RuntimeError as exc:  # Drake's own refusals while building the plant
            raise CasprImportError(
                str(self.files["bodies"]),
                "links",
                f"Drake refused the plant: {' '.join(str(exc).split())[:400]}",
            ) from None


def _default_operational_space(links: Links, data: dict, origins: _Origins, source: str) -> tuple[dict, str]:
    """The importer's operational space for a model that defines none (module docstring)."""
    body = links.bodies[-1]["name"]
    end = links.end_locations[-1].tolist()
    probe = dict(data, operational_space={"type": "position", "body": body, "offset": end, "axes": "xyz"})
    axes = "".join(a for a, moves in zip("xyz", _moving_rows(origins.build(probe, source))) if moves)
    where = f"{links.paths[-1]} ({body}, the last link)"
    if axes:
        return (
            {"type": "position", "body": body, "offset": end, "axes": axes},
            f"the model defines no default operational space: the position of {where}'s end_location "
            f"{end}, world axes {axes} (those it moves along at q_initial and {PROBE_POSES} seeded poses)",
        )
    probe = dict(data, operational_space={"type": "orientation", "body": body})
    angles = [
        a for a, moves in zip(("roll", "pitch", "yaw"), _moving_rows(origins.build(probe, source))) if moves
    ]
    if not angles:
        raise CasprImportError(
            str(origins.files["bodies"]),
            links.paths[-1],
            "the model defines no default operational space and the "
            "last link neither moves nor turns: choose an operational set with --op-set",
        )
    return (
        {"type": "orientation", "body": body, "angles": angles},
        f"the model defines no default operational space and {where}'s end point does not move: "
        f"its orientation angles {', '.join(angles)}",
    )


def _header(
    name: str,
    folder: Path,
    files: dict[str, Path],
    links: Links,
    cables: CableSet,
    op: OperationalSet,
    choices: list[str],
) -> list[str]:
    op_file = files.get("operational_spaces")
    op_line = f"{op.path}" if op.path else "none defined: the importer's rule (see choices)"
    lines = [
        f"{name}: imported from CASPR by `drake-cable import caspr`; edit freely (re-importing overwrites).",
        f"Source folder: {folder}",
        f"  bodies            <- {files['bodies'].name}: links/link_rigid[1..{len(links.bodies)}]",
        f"  cables            <- {files['cables'].name}: {cables.path} ({len(cables.cables)} cables; "
        f"sets in the file: {', '.join(cables.available)})",
        f"  operational_space <- {op_file.name if op_file else '(no *_operational_spaces.xml)'}: {op_line}"
        + (f" (sets in the file: {', '.join(op.available)})" if op.available else ""),
        f"CASPR model: {name}. q = the links' joint coordinates in link order (CASPR's q, v = q-dot).",
        "Units SI (m, kg, kg m^2, rad, N); gravity 9.81 m/s^2 along -z (CASPR's). Numbers are CASPR's,",
        "written to reload exactly. Choices made by the importer:",
    ]
    lines += [f"  - {c}" for c in choices]
    lines.append(
        "Not imported: trajectories (*_trajectories.xml) and plotting data (display_range, view_angle, marker_id)."
    )
    return lines


def import_caspr_folder(
    folder: str | Path, out: str | Path, cable_set: str | None = None, op_set: str | None = None
) -> ImportReport:
    """Import the CASPR model in ``folder`` into the model file ``out`` (module docstring).

    Args:
        folder: a CASPR model folder (CASPR's ``data/model_config/models/...``).
        out: the model file to write (its folder is created).
        cable_set: the ``cable_set`` id to use (default: the file's ``default_cable_set``).
        op_set: the ``operational_set`` id to use (default: the file's default, else the rule).

    Raises:
        CasprImportError: ``FILE: ELEMENT: reason`` for any fault or anything the model format
            cannot express; nothing is written then.
    """
    folder, out = Path(folder), Path(out)
    files = find_model_files(folder)
    if op_set is not None and "operational_spaces" not in files:
        raise CasprImportError(
            str(folder), "", f"--op-set {op_set!r}: the folder has no *_operational_spaces.xml"
        )
    name = files["bodies"].name[: -len(SUFFIXES["bodies"])]
    links = read_links(_read_root(files["bodies"], "bodies_system"))
    cables = read_cable_set(_read_root(files["cables"], "cables"), links, cable_set)
    op_file = files.get("operational_spaces")
    op = read_operational_set(_read_root(op_file, "operational_spaces") if op_file else None, links, op_set)
    data = {
        "name": name,
        "description": f"CASPR model {name} ({folder.name}), cable set {cables.set_id}",
        "bodies": links.bodies,
        "cables": cables.cables,
        "operational_space": op.space,
    }
    origins = _Origins(files, links, cables, op)
    choices = links.choices + cables.choices + op.choices
    if op.space is None:
        data["operational_space"], choice = _default_operational_space(links, data, origins, str(out))
        choices.append(choice)
    text = model_text(_header(name, folder, files, links, cables, op, choices), data)
    robot = origins.build(text, str(out))
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(out.name + ".partial")
    partial.write_text(text)
    partial.replace(out)
    return ImportReport(out, name, folder, files, cables.set_id, op.set_id, choices, robot)
