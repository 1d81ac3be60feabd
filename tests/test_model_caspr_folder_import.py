"""Importing a CASPR folder: the files, the header, the written file (it loads, and reloads to
the imported robot), errors mapped back to CASPR elements, the command line, and the three
bundled robots imported from CASPR's own folders equal to today's model files."""

import subprocess
import sys

import numpy as np
import pytest

import drake_cable as dc
from drake_cable.cli import main
from drake_cable.model.caspr import CasprImportError, import_caspr_folder
from tests.caspr_fixtures import cable_set, caspr_reference, four_cables, link, op_set, position, write_model


def _toy(tmp_path):
    return write_model(
        tmp_path / "toy",
        [link(1, "S_EULER_XYZ", q_initial=[0.1, 0, 0])],
        op_sets=[op_set("tip", [position(1, (0, 0.3, 0))])],
        default_op_set="tip",
    )


def test_the_header_says_where_everything_came_from(tmp_path):
    folder = _toy(tmp_path)
    report = import_caspr_folder(folder, tmp_path / "deep" / "toy.yaml")
    text = report.out.read_text()
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert header[0].startswith("# Toy: imported from CASPR")
    assert f"# Source folder: {folder}" in header
    assert any("Toy_bodies.xml: links/link_rigid[1..1]" in line for line in header)
    assert any(
        "Toy_cables.xml: cable_set[@id='main'] (4 cables; sets in the file: main)" in line for line in header
    )
    assert any("Toy_operational_spaces.xml: operational_set[@id='tip']" in line for line in header)
    assert all(f"#   - {choice}" in text for choice in report.choices)
    assert report.files == {
        "bodies": folder / "Toy_bodies.xml",
        "cables": folder / "Toy_cables.xml",
        "operational_spaces": folder / "Toy_operational_spaces.xml",
    }


def test_the_written_file_reloads_to_the_imported_robot(tmp_path):
    report = import_caspr_folder(_toy(tmp_path), tmp_path / "toy.yaml")
    again = dc.load_robot(report.out)
    q = report.robot.q_initial + 0.1
    for term in ("cable_lengths", "cable_jacobian", "mass_matrix", "gravity", "operational_coordinates"):
        np.testing.assert_array_equal(getattr(again, term)(q), getattr(report.robot, term)(q))
    assert not list(tmp_path.glob("*.partial"))


def test_folder_faults(tmp_path):
    with pytest.raises(CasprImportError, match="no such folder"):
        import_caspr_folder(tmp_path / "none", tmp_path / "x.yaml")
    (tmp_path / "empty").mkdir()
    with pytest.raises(CasprImportError, match=r"no \*_bodies.xml file"):
        import_caspr_folder(tmp_path / "empty", tmp_path / "x.yaml")
    folder = _toy(tmp_path)
    (folder / "Other_bodies.xml").write_text((folder / "Toy_bodies.xml").read_text())
    with pytest.raises(
        CasprImportError, match=r"more than one \*_bodies.xml \(Other_bodies.xml, Toy_bodies.xml\)"
    ):
        import_caspr_folder(folder, tmp_path / "x.yaml")


def test_a_file_of_another_kind_is_refused(tmp_path):
    folder = _toy(tmp_path)
    (folder / "Toy_cables.xml").write_text("<trajectories/>")
    with pytest.raises(
        CasprImportError, match="Toy_cables.xml: trajectories: the root element must be <cables>"
    ):
        import_caspr_folder(folder, tmp_path / "x.yaml")


def test_hostile_xml_is_refused_as_an_import_error_naming_the_file(tmp_path):
    folder = _toy(tmp_path)
    bomb = '<?xml version="1.0"?><!DOCTYPE c [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]><cables>&b;</cables>'
    (folder / "Toy_cables.xml").write_text(bomb)
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "x.yaml")
    assert (
        info.value.file == str(folder / "Toy_cables.xml")
        and "entity declarations are refused" in info.value.reason
    )


def test_a_singular_mass_matrix_is_refused_naming_the_links(tmp_path):
    rod = [link(1, "S_EULER_XYZ", com=(0, 0, 0.2), inertia=(0.01, 0.01, 0, 0, 0, 0), end=(0, 0, 0.4))]
    folder = write_model(tmp_path / "rod", rod, [cable_set("main", four_cables())])
    with pytest.raises(CasprImportError) as info:
        import_caspr_folder(folder, tmp_path / "x.yaml")
    error = info.value
    assert error.file == str(folder / "Toy_bodies.xml") and error.field == "links"
    assert "not positive definite" in error.reason and "link_1 = links/link_rigid[1]" in error.reason
    assert not (tmp_path / "x.yaml").exists()


def test_the_command_line(tmp_path, capsys):
    folder = _toy(tmp_path)
    out = tmp_path / "toy.yaml"
    assert main(["import", "caspr", str(folder), "--out", str(out)]) == 0
    assert "CASPR model Toy, cable set main, op set tip" in capsys.readouterr().out
    assert main(["import", "caspr", str(folder), "--cable-set", "nope", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert (
        err == f"drake-cable: error: {folder / 'Toy_cables.xml'}: cables: no cable set 'nope' (sets: main)\n"
    )
    assert main(["import", "caspr", str(folder), "--op-set", "nope", "--out", str(out)]) == 2
    assert "operational_spaces: no operational set 'nope' (sets: tip)" in capsys.readouterr().err


def test_the_console_script_prints_one_line_and_exits_2(tmp_path):
    folder = _toy(tmp_path)
    (folder / "Toy_bodies.xml").write_bytes(
        b'<?xml version="1.0" encoding="utf-8"?><bodies_system><links>\xff'
    )
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "drake_cable.cli",
            "import",
            "caspr",
            str(folder),
            "--out",
            str(tmp_path / "x.yaml"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.count("\n") == 1 and "Toy_bodies.xml: not UTF-8 text" in run.stderr


# The three robots of the paper, imported from CASPR's folders, against the bundled files.
BUNDLED = {
    "bmarm": ("BMArm", {}),
    "spiderarm": ("SpiderBot_UR3", {"cable_set": "CUcablerobot", "op_set": "ee_position"}),
    "fastkit_planar": ("FASTKIT_Planar", {"cable_set": "original", "op_set": "ee_position"}),
}


def _poses(robot, count=20, seed=0):
    rng = np.random.default_rng(seed)
    low = np.maximum(robot.q_min, robot.q_initial - 0.5)
    high = np.minimum(robot.q_max, robot.q_initial + 0.5)
    return [robot.q_initial] + [rng.uniform(low, high) for _ in range(count)]


@pytest.mark.parametrize("bundled", sorted(BUNDLED))
def test_the_bundled_robots_import_from_caspr_equal_to_their_model_files(tmp_path, robots, bundled):
    folder, options = BUNDLED[bundled]
    report = import_caspr_folder(caspr_reference() / folder, tmp_path / f"{bundled}.yaml", **options)
    mine, ours = report.robot, robots[bundled]
    assert (mine.n, mine.m, mine.p, mine.r) == (ours.n, ours.m, ours.p, ours.r)
    for a, b in zip(mine.actuation_bounds(), ours.actuation_bounds()):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(mine.q_initial, ours.q_initial)
    rng = np.random.default_rng(1)
    for q in _poses(ours):
        v = rng.normal(size=ours.n)
        np.testing.assert_allclose(mine.cable_lengths(q), ours.cable_lengths(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine.cable_jacobian(q), ours.cable_jacobian(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine.mass_matrix(q), ours.mass_matrix(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine.bias(q, v), ours.bias(q, v), rtol=0, atol=1e-12)
        np.testing.assert_allclose(mine.gravity(q), ours.gravity(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            mine.operational_coordinates(q), ours.operational_coordinates(q), rtol=0, atol=1e-12
        )


def test_the_library_copies_of_the_bundled_robots_import_the_same(tmp_path):
    library = caspr_reference() / "library" / "models"
    for folder in ("MCDM/BMArm", "HCDM/SpiderBot_UR3", "HCDM/FASTKIT_Planar"):
        a = import_caspr_folder(library / folder, tmp_path / "a.yaml").out.read_text().splitlines()
        b = import_caspr_folder(caspr_reference() / folder.split("/")[1], tmp_path / "b.yaml").out.read_text()
        assert [line for line in a if "Source folder" not in line] == [
            line for line in b.splitlines() if "Source folder" not in line
        ]
