"""Seeded generator of XML cases for the input fuzz corpus (see ``tests/fuzz_inputs.py``):
URDF/SDFormat/MJCF files named by a model file's ``multibody`` field, and CASPR model folders
for ``import_caspr_folder``. Hostile XML (entities, nesting, size, encodings), non-finite and
huge numbers, faults Drake's parser or the loader must refuse, includes, and valid files."""

from __future__ import annotations

import math
import random

from tests import caspr_fixtures as cx
from tests.fuzz_inputs import Case, dump

SEED = 1312
MODEL = "model.yaml"

PLANAR_URDF = """<?xml version="1.0"?>
<robot name="planar_test">
  <link name="slider"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 -0.3"/><mass value="1"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial></link>
  <joint name="base" type="revolute">
    <parent link="world"/><child link="slider"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.2 -0.3 0.5"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="slider"/><child link="arm"/>
    <origin xyz="0.3 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="30" velocity="1"/>
  </joint>
  GEOMETRY
</robot>
"""
HEAD_SDF = """<?xml version="1.0"?>
<sdf version="1.7">
  <model name="uni">
    <link name="post"><pose>0 0 1 0 0 0</pose>
      <inertial><mass>1</mass><inertia><ixx>0.1</ixx><iyy>0.1</iyy><izz>0.05</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial></link>
    <joint name="mount" type="fixed"><parent>world</parent><child>post</child></joint>
    <link name="head"><pose>0.2 0.1 1.5 0.3 0 0.2</pose>
      <inertial><pose>0 0 0.1 0 0 0</pose><mass>0.8</mass><inertia><ixx>0.02</ixx><iyy>0.03</iyy><izz>0.04</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial></link>
    <joint name="neck" type="universal">
      <parent>post</parent><child>head</child>
      <axis><xyz>1 0 0</xyz></axis><axis2><xyz>0 1 0</xyz></axis2>
    </joint>
    INCLUDE
  </model>
</sdf>
"""
MJCF = """<mujoco model="mj_arm">
  <worldbody>
    <body name="upper" pos="0 0 1" euler="0 0 30">
      <joint name="shoulder" type="hinge" axis="0 1 0" range="-1 1" limited="true"/>
      <inertial pos="0 0 -0.25" mass="1.0" diaginertia="0.02 0.02 0.001"/>
      <body name="lower" pos="0 0 -0.5">
        <joint name="elbow" type="hinge" axis="1 0 0"/>
        <inertial pos="0 0 -0.2" mass="0.5" diaginertia="0.008 0.008 0.0005"/>
      </body>
    </body>
  </worldbody>
  INCLUDE
</mujoco>
"""


def _model(file: str, kind: str) -> dict:
    cables = {
        "urdf": [("slider", [0.1, 0, 0]), ("slider", [0, 0.1, 0]), ("arm", [0, 0, -0.3]), ("arm", [0.05, 0, -0.3])],
        "sdf": [("head", [0, 0.05, 0.1]), ("head", [0.05, 0, 0.1]), ("head", [-0.05, 0, 0.1]), ("head", [0, -0.05, 0.1])],
        "mjcf": [("upper", [0, 0.05, -0.2]), ("upper", [0.05, 0, -0.2]), ("lower", [0, 0.05, -0.3]), ("lower", [0.05, 0, -0.3])],
    }[kind]  # fmt: skip
    anchors = [[2, 1, 2], [-2, 1, 2], [1, -2, 2], [-1, -2, -1]]
    if kind == "urdf":  # anchors that hold the planar arm at rest about q = 0 (the run's preflight)
        anchors = [[1.8, 0.9, 0.2], [-0.9, -1.4, 1.9], [0.1, -1.5, 0.5], [1.1, 0.5, 1.7]]
    body = {"urdf": "arm", "sdf": "head", "mjcf": "lower"}[kind]
    return {
        "name": f"mb_{kind}",
        "multibody": {"file": file},
        "cables": [
            {"name": f"c{i}", "f_max": 200, "route": [{"world": a}, {"body": b, "point": p}]}
            for i, (a, (b, p)) in enumerate(zip(anchors, cables))
        ],
        "operational_space": {"type": "position", "body": body},
    }


def _files(kind: str, xml: str | bytes, extra: dict | None = None) -> dict[str, bytes]:
    name = {"urdf": "robot.urdf", "sdf": "robot.sdf", "mjcf": "robot.xml"}[kind]
    data = xml.encode() if isinstance(xml, str) else xml
    return {MODEL: dump(_model(name, kind)).encode(), name: data, **(extra or {})}


def _mb(label: str, kind: str, xml, field: str | None = "multibody.file", expect="error", extra=None) -> Case:
    return Case("multibody", f"{label}:{kind}", _files(kind, xml, extra), MODEL, expect, field)


LAUGHS = (
    '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY l0 "lol">'
    + "".join(f'<!ENTITY l{i} "{("&l" + str(i - 1) + ";") * 10}">' for i in range(1, 10))
    + "]>"
)


def _declared(text: str, encoding: str) -> str:
    """``text`` with an XML declaration naming ``encoding``."""
    body = text[text.index("?>") + 2 :] if text.startswith("<?xml") else text
    return f'<?xml version="1.0" encoding="{encoding}"?>' + body


def hostile(kind: str, text: str, rng: random.Random) -> list[tuple[str, bytes]]:
    """(label, bytes) of hostile variants of an XML file."""
    root_end = text.rindex("</")
    body = text[text.index("?>") + 2 :] if text.startswith("<?xml") else text
    return [
        ("billion-laughs", (LAUGHS + body.replace("</", "<x>&l9;</x></", 1)).encode()),
        ("external-entity", ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY s SYSTEM "file:///etc/passwd">]>' + body.replace("</", "<x>&s;</x></", 1)).encode()),
        ("deep-nesting", (text[:root_end] + "<a>" * 100_000 + "</a>" * 100_000 + text[root_end:]).encode()),
        ("many-elements", (text[:root_end] + "<a/>" * 210_000 + text[root_end:]).encode()),
        ("huge", (text[:root_end] + "<!--" + " " * (5 << 20) + "-->" + text[root_end:]).encode()),
        ("utf-16", text.encode("utf-16")),
        ("latin-1-declared", _declared(text, "ISO-8859-1").encode()),
        ("not-utf-8", text.replace("</", "<!-- caf\xe9 --></", 1).encode("latin-1")),
        ("binary", bytes(rng.randrange(256) for _ in range(3000))),
        ("truncated", text[: len(text) // 2].encode()),
        ("empty", b""),
        ("two-roots", (text + "<robot/>").encode()),
    ]  # fmt: skip


def multibody_cases() -> list[Case]:
    rng = random.Random(SEED)
    urdf = PLANAR_URDF.replace("GEOMETRY", "")
    sdf = HEAD_SDF.replace("INCLUDE", "")
    mjcf = MJCF.replace("INCLUDE", "")
    out = [_mb("valid", "urdf", urdf, None, "valid"), _mb("valid", "sdf", sdf, None, "valid")]
    out.append(_mb("valid", "mjcf", mjcf, None, "valid"))
    mesh = '<link name="shell"><visual><geometry><mesh filename="package://drake/nothing.obj"/></geometry></visual></link><joint name="w" type="fixed"><parent link="arm"/><child link="shell"/></joint>'
    out.append(_mb("valid-mesh-ignored", "urdf", PLANAR_URDF.replace("GEOMETRY", mesh), None, "valid"))
    for kind, text in (("urdf", urdf), ("sdf", sdf), ("mjcf", mjcf)):
        for label, data in hostile(kind, text, rng):
            out.append(_mb(f"hostile-{label}", kind, data))
    numbers = {
        "mass-nan": ('<mass value="2"/>', '<mass value="nan"/>'),
        "mass-inf": ('<mass value="2"/>', '<mass value="inf"/>'),
        "mass-1e308": ('<mass value="2"/>', '<mass value="1e308"/>'),
        "mass-negative": ('<mass value="2"/>', '<mass value="-1"/>'),
        "mass-text": ('<mass value="2"/>', '<mass value="heavy"/>'),
        "mass-overflow": ('<mass value="2"/>', '<mass value="1e400"/>'),
        "inertia-nan": ('ixx="0.1"', 'ixx="nan"'),
        "inertia-1e308": ('ixx="0.1"', 'ixx="1e308"'),
        "inertia-negative": ('ixx="0.1"', 'ixx="-0.1"'),
        "origin-nan": ('<origin xyz="0.1 0 0"/>', '<origin xyz="nan 0 0"/>'),
        "origin-1e308": ('<origin xyz="0.1 0 0"/>', '<origin xyz="1e308 0 0"/>'),
        "joint-origin-inf": ('xyz="0.1 0.2 0.3"', 'xyz="inf 0.2 0.3"'),
        "joint-rpy-1e308": ('rpy="0.2 -0.3 0.5"', 'rpy="1e308 -0.3 0.5"'),
        "axis-zero": ('<axis xyz="1 1 0"/>', '<axis xyz="0 0 0"/>'),
        "axis-nan": ('<axis xyz="1 1 0"/>', '<axis xyz="nan 1 0"/>'),
        "limit-nan": ('lower="-0.5"', 'lower="nan"'),
        "limit-crossed": ('lower="-0.5" upper="0.5"', 'lower="0.5" upper="-0.5"'),
        "limit-1e308": ('upper="0.5"', 'upper="1e308"'),
        "joint-floating": ('name="base" type="revolute"', 'name="base" type="floating"'),
        "joint-unknown-type": ('name="base" type="revolute"', 'name="base" type="wobbly"'),
        "unknown-parent": ('<parent link="slider"/>', '<parent link="nowhere"/>'),
        "missing-child": ('<child link="arm"/>', ""),
        "duplicate-attribute": ('<mass value="2"/>', '<mass value="2" value="3"/>'),
    }
    for label, (old, new) in numbers.items():
        assert old in urdf, label
        out.append(_mb(f"urdf-{label}", "urdf", urdf.replace(old, new, 1)))
    for label, (old, new) in {
        "mass-nan": ("<mass>0.8</mass>", "<mass>nan</mass>"),
        "mass-1e308": ("<mass>0.8</mass>", "<mass>1e308</mass>"),
        "pose-inf": ("<pose>0 0 1 0 0 0</pose>", "<pose>inf 0 1 0 0 0</pose>"),
        "axis-zero": ("<axis><xyz>1 0 0</xyz></axis>", "<axis><xyz>0 0 0</xyz></axis>"),
    }.items():
        out.append(_mb(f"sdf-{label}", "sdf", sdf.replace(old, new, 1)))
    for label, (old, new) in {
        "mass-nan": ('mass="1.0"', 'mass="nan"'),
        "mass-1e308": ('mass="1.0"', 'mass="1e308"'),
        "pos-inf": ('pos="0 0 -0.5"', 'pos="inf 0 -0.5"'),
        "range-nan": ('range="-1 1"', 'range="nan 1"'),
    }.items():
        out.append(_mb(f"mjcf-{label}", "mjcf", mjcf.replace(old, new, 1)))
    # includes: other files the parser would read (not screened before): refused
    part_sdf = b'<?xml version="1.0"?><sdf version="1.7"><model name="part"><link name="p"/></model></sdf>'
    bomb_sdf = (LAUGHS + '<sdf version="1.7"><model name="p"><link name="&l9;"/></model></sdf>').encode()
    include = "<include><uri>part.sdf</uri><name>part</name></include>"
    out.append(_mb("sdf-include", "sdf", HEAD_SDF.replace("INCLUDE", include), extra={"part.sdf": part_sdf}))
    out.append(
        _mb("sdf-include-bomb", "sdf", HEAD_SDF.replace("INCLUDE", include), extra={"part.sdf": bomb_sdf})
    )
    package = "<include><uri>package://drake/examples/acrobot/Acrobot.sdf</uri></include>"
    out.append(_mb("sdf-include-package", "sdf", HEAD_SDF.replace("INCLUDE", package)))
    out.append(_mb("mjcf-include", "mjcf", MJCF.replace("INCLUDE", '<include file="part.xml"/>'),
                   extra={"part.xml": b"<mujoco><worldbody/></mujoco>"}))  # fmt: skip
    out.append(
        _mb("urdf-missing-file", "urdf", urdf, extra={MODEL: dump(_model("nothere.urdf", "urdf")).encode()})
    )
    return out


# ---------------------------------------------------------------- CASPR folders


def _caspr_files(links: list[str], cables: list[str] | None = None, ops: str = "") -> dict[str, bytes]:
    head = '<?xml version="1.0" encoding="utf-8"?>\n'
    cables = cables if cables is not None else cx.four_cables()
    return {
        "toy/Toy_bodies.xml": (head + '<!DOCTYPE bodies_system SYSTEM "../templates/bodies.dtd">\n'
                               f"<bodies_system><links>{''.join(links)}</links></bodies_system>\n").encode(),
        "toy/Toy_cables.xml": (head + f'<cables default_cable_set="main">{cx.cable_set("main", cables)}</cables>\n').encode(),
        "toy/Toy_operational_spaces.xml": (head + f'<operational_spaces default_operational_set="">{ops}</operational_spaces>\n').encode(),
    }  # fmt: skip


def _caspr(label: str, files: dict[str, bytes], field: str | None, expect: str = "error") -> Case:
    return Case("caspr", f"caspr-{label}", files, "toy", expect, field)


def caspr_cases() -> list[Case]:
    rng = random.Random(SEED + 1)
    good_link = cx.link(1, "R_X", q_initial=[0.1])
    out = [_caspr("valid", _caspr_files([good_link]), None, "valid")]
    for label, kwargs, field in (
        ("mass-nan", {"mass": "nan"}, "link_rigid[1]"),
        ("mass-inf", {"mass": "inf"}, "link_rigid[1]"),
        ("mass-1e308", {"mass": "1e308"}, "link_rigid[1]"),
        ("mass-overflow", {"mass": "1e400"}, "link_rigid[1]"),
        ("mass-negative", {"mass": "-1"}, "link_rigid[1]"),
        ("mass-text", {"mass": "heavy"}, "link_rigid[1]"),
        ("com-1e308", {"com": (1e308, 0, 0)}, "link_rigid[1]"),
        ("location-1e300", {"location": (0, 1e300, 0)}, "link_rigid[1]"),
        ("inertia-1e308", {"inertia": (1e308, 0.1, 0.1, 0, 0, 0)}, "link_rigid[1]"),
        ("q_initial-nan", {"q_initial": "nan"}, "link_rigid[1]"),
        ("q_initial-1e308", {"q_initial": "1e308"}, "link_rigid[1]"),
        ("q_min-nan", {"q_min": "nan"}, "link_rigid[1]"),
        ("end-inf", {"end": (0, float("inf"), 0)}, "link_rigid[1]"),
        ("joint-unknown", {"joint_type": "R_W"}, "link_rigid[1]"),
        ("joint-quaternion", {"joint_type": "S_QUATERNION"}, "link_rigid[1]"),
    ):
        kwargs = {"q_initial": [0.1], **kwargs}
        out.append(_caspr(label, _caspr_files([cx.link(1, **kwargs)]), field))
    corners = [(0.5, 0, 0.3), (-0.5, 0, 0.3), (0, 0.5, -0.3)]
    for label, cable, field in (
        ("force-max-nan", cx.cable("c", [cx.point(0, (1, 0, 1)), cx.point(1, (0, 0.2, 0))], f_max="nan"), "cable_ideal"),
        ("force-max-overflow", cx.cable("c", [cx.point(0, (1, 0, 1)), cx.point(1, (0, 0.2, 0))], f_max="1e400"), "cable_ideal"),
        ("force-min-negative", cx.cable("c", [cx.point(0, (1, 0, 1)), cx.point(1, (0, 0.2, 0))], f_min="-5"), "cable_ideal"),
        ("attachment-1e308", cx.cable("c", [cx.point(0, (1e308, 0, 1)), cx.point(1, (0, 0.2, 0))]), "cable_ideal"),
        ("attachment-same", cx.cable("c", [cx.point(1, (0, 0.2, 0)), cx.point(1, (0, 0.2, 0))]), "cable_ideal"),
        ("pulley-radius-zero", cx.cable("c", [cx.pulley((1, 0, 1), (0, 0, 1), 0), cx.point(1, (0, 0.2, 0))]), "cable_ideal"),
        ("pulley-radius-nan", cx.cable("c", [cx.pulley((1, 0, 1), (0, 0, 1), "nan"), cx.point(1, (0, 0.2, 0))]), "cable_ideal"),
        # link 1 turns about x by q_initial = 0.1: its point (0, 0.2, 0) is then at (0, 0.2 cos 0.1, 0.2 sin 0.1)
        ("pulley-on-body-point", cx.cable("c", [cx.pulley((0, 0.2 * math.cos(0.1), 0.2 * math.sin(0.1)), (0, 0, 1), 0.05), cx.point(1, (0, 0.2, 0))]), "cable_ideal"),
        ("attachment-unknown-link", cx.cable("c", [cx.point(0, (1, 0, 1)), cx.point(7, (0, 0.2, 0))]), "cable_ideal"),
    ):  # fmt: skip
        cables = [
            cx.cable(f"k{i}", [cx.point(0, c), cx.point(1, (0.05 * c[0], 0.2, 0.05 * c[1]))])
            for i, c in enumerate(corners)
        ]
        files = _caspr_files([cx.link(1, q_initial=[0.1], location=(0, 0, 0))], cables + [cable])
        out.append(_caspr(label, files, field))
    base = _caspr_files([good_link])
    for which in ("bodies", "cables"):
        path = f"toy/Toy_{which}.xml"
        text = base[path].decode()
        for label, data in hostile("caspr", text, rng):
            out.append(_caspr(f"{which}-hostile-{label}", {**base, path: data}, None))
    missing = dict(base)
    del missing["toy/Toy_cables.xml"]
    out.append(_caspr("missing-cables-file", missing, None))
    out.append(_caspr("empty-folder", {"toy/README": b"nothing"}, None))
    return out
