"""scripts/caspr_library.py: the library table, on a small library of our own and (where CASPR's
library is on the machine) the committed docs/caspr_library.md is what the script writes."""

import importlib.util
import sys
from pathlib import Path

from tests.caspr_fixtures import cable, cable_set, caspr_reference, four_cables, link, point, write_model

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("caspr_library", REPO / "scripts" / "caspr_library.py")
caspr_library = importlib.util.module_from_spec(_spec)
sys.modules["caspr_library"] = caspr_library  # its dataclasses look their module up
_spec.loader.exec_module(caspr_library)


def _small_library(root: Path) -> Path:
    models = root / "models"
    write_model(models / "Good", [link(1, "S_EULER_XYZ")], prefix="Good")
    write_model(models / "Cased", [link(1, "S_EULER_XYZ")], prefix="Cased")
    spring = cable("s", [point(0, (1, 0, 0)), point(1, (0, 0.2, 0))], tag="cable_linear_spring")
    write_model(
        models / "Spring", [link(1, "S_EULER_XYZ")], [cable_set("main", four_cables()[:3] + [spring])]
    )
    (models / "models_list.csv").write_text(
        "Good one,/Good/,Good_bodies.xml,Good_cables.xml,x,y\n"
        "Cased one,/CASED/,Cased_bodies.xml,c,x,y\n"
        "Springy,/Spring/,a,b,c,d\n"
        "Gone,/Gone/,a,b,c,d\n"
    )
    return root


def test_the_table_counts_and_rows(tmp_path):
    library = _small_library(tmp_path / "library")
    seen = []
    page = caspr_library.build_table(
        library, {"runs untuned": lambda r: seen.append(r) or ("ran" if r else "—")}
    )
    assert (
        "* **public** (4 listed; 2 present as listed, 1 only under another letter case): **2 imported and loaded**, 2 refused (1 non-ideal cables (spring, variable stiffness); 1 listed folder missing); start pose statically feasible for 2 of 2."
        in page
    )
    rows = [line for line in page.splitlines() if line.startswith("| public")]
    assert len(rows) == 4 and len(seen) == 4
    assert rows[0].startswith(
        "| public | Good one | `models/Good` | imported (cable set `main`, op space by the importer's rule) | yes (3, 4, 0, 3) | yes | ran |"
    )
    assert "`models/CASED`, present as `Cased`: the list's letter case differs" in rows[1] and rows[
        1
    ].endswith("| ran |")
    assert "refused: `models/Spring/Toy_cables.xml: cable_set[@id='main']/cable_linear_spring[1]" in rows[2]
    assert rows[3].endswith("| refused: `listed folder models/Gone does not exist` | — | — | — |")


def test_the_committed_table_is_what_the_script_writes():
    library = caspr_reference() / "library"
    committed = (REPO / "docs" / "caspr_library.md").read_text()
    assert caspr_library.build_table(library) == committed, "run: python scripts/caspr_library.py"
