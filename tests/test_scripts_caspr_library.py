"""scripts/caspr_library.py: the library table, on a small library of our own and (where CASPR's
library is on the machine) the committed docs/caspr_library.md is what the script writes."""

import importlib.util
import sys
from pathlib import Path

import pytest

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


def test_the_runs_column_reads_the_stored_runs(tmp_path):
    library = _small_library(tmp_path / "library")
    runs = {
        "models_Good": {
            "success": True,
            "failure_time": None,
            "failure_reason": "",
            "rmse": 1.5e-4,
            "max_error": 3e-4,
            "goal": 0.002,
            "size": 0.02,
            "shape": "circle",
            "tick_p50_ms": 0.41,
            "ticks": 1000,
        },
        "models_CASED": {
            "success": False,
            "failure_time": 0.0,
            "failure_reason": "infeasible start pose: no actuation ...",
            "rmse": None,
            "max_error": None,
            "goal": 0.002,
            "size": 0.02,
            "shape": "circle",
            "tick_p50_ms": None,
            "ticks": 0,
        },
    }
    page = caspr_library.build_table(library, {"runs untuned": caspr_library.runs_column(runs)})
    rows = [line for line in page.splitlines() if line.startswith("| public")]
    assert rows[0].endswith(
        "| **tracks**: RMSE 0.00015 m, max 0.0003 m (goal ≤ 0.002 m, circle s = 0.02 m), tick p50 0.41 ms |"
    )
    assert rows[1].endswith("| not run: **infeasible start pose** (no tensions hold q_initial) |")
    assert rows[2].endswith("| — |")  # refused: nothing to run
    failed = dict(runs["models_Good"], success=False, failure_time=3.2, failure_reason="tracking error | big")
    cell = caspr_library.describe_run(failed)
    assert cell.startswith("**fails** at 3.20 s: tracking error \\| big") and "tick p50 0.41 ms" in cell
    assert caspr_library.describe_run(None) == "not run yet"


def test_a_run_entry_comes_from_the_summary():
    summary = {
        "success": False,
        "failure_time": 1.25,
        "failure_reason": "tracking error 0.01 m exceeds max_tracking_error 0.005 m",
        "rmse": {"x": 3e-3, "y": 4e-3, "rot_z": 1.0},
        "max_tracking_error": 0.01,
        "controller_time_ms": {"p50": 0.3},
        "ticks": 125,
        "first_run": {"tracking_goal": 0.005, "trajectory_size": 0.05},
        "settings": {"trajectory": {"shape": "spherical_helix"}},
    }
    entry = caspr_library._summary_entry(summary)
    assert entry["rmse"] == pytest.approx(5e-3)  # √(x² + y²): the position rows only
    assert entry["goal"] == 0.005 and entry["shape"] == "spherical_helix" and entry["tick_p50_ms"] == 0.3


@pytest.mark.slow
def test_a_stored_untuned_run_is_what_try_gives_today(tmp_path):
    """The stored runs are not stale: one small model's 10 s run again gives its stored figures
    (the run is deterministic; the tick time is wall clock and left out)."""
    library = caspr_reference() / "library"
    runs = caspr_library.load_runs()
    key = "models_examples_Example_point_XZ"
    assert key in runs, "run: python scripts/caspr_library.py --run"
    entry = next(
        e for e in caspr_library.library_entries(library) if e.listed == "models/examples/Example_point_XZ"
    )
    row = caspr_library.import_entry(entry, tmp_path)
    again = caspr_library.run_model(Path(row.report.out), tmp_path / "run")
    stored = runs[key]
    for field in (
        "success",
        "failure_time",
        "failure_reason",
        "rmse",
        "max_error",
        "goal",
        "size",
        "shape",
        "ticks",
    ):
        assert again[field] == stored[field], field
