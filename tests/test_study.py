"""The Table IV robustness study: quick mode writes all nine rows; a failing case is a Fail."""

import numpy as np
import pytest
import yaml

from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario, resolve_scenario_path
from drake_cable.study import case_scenario, load_study, run_study


def test_measured_feedback_tracks_the_bmarm_star_within_twice_the_true_state_rmse():
    s = load_scenario("bmarm_star")
    true_state = run_scenario(s)
    s.feedback.mode = "measured"
    measured = run_scenario(s)
    assert measured.success, measured.summary["failure_reason"]

    def total(run):
        return float(np.sqrt(sum(v**2 for v in run.summary["rmse"].values())))

    assert total(measured) <= 2.0 * total(true_state)
    assert total(measured) > total(true_state)  # the noise does reach the controller
    assert "estimator" in measured.trace and np.all(measured.trace["estimator"][:, 2] == 1.0)


def test_noisy_runs_are_reproducible_from_the_seed():
    s = load_scenario("spiderarm_rose")
    s.duration = 0.3
    s.feedback.mode = "measured"
    a = run_scenario(s).trace["estimate"]
    b = run_scenario(s).trace["estimate"]
    np.testing.assert_array_equal(a, b)
    s.feedback.seed = 7
    c = run_scenario(s).trace["estimate"]
    assert not np.array_equal(a, c)


def test_the_shipped_study_lists_the_nine_cases_of_table_iv():
    study = load_study("table4")
    assert [(c.robot_label, c.trajectory_label) for c in study.cases] == [
        ("BMArm", "Star"),
        ("BMArm", "Toroidal"),
        ("BMArm", "Spherical helix"),
        ("SpiderArm", "Rose"),
        ("SpiderArm", "Cylinder sine wave"),
        ("SpiderArm", "Spherical helix"),
        ("FASTKIT", "Star"),
        ("FASTKIT", "Cylinder sine wave"),
        ("FASTKIT", "Rectangular"),
    ]
    assert study.feedback.mode == "measured"


@pytest.mark.slow
@pytest.mark.parametrize("quick", [True])
def test_quick_study_writes_all_nine_rows(tmp_path, quick):
    data = yaml.safe_load(resolve_scenario_path("table4").read_text())
    data["quick_duration"] = 0.2  # shorter than the shipped quick mode (0.5 s, the notebook's)
    study = tmp_path / "table4.yaml"
    study.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / "out"
    rows = run_study(study, out, quick=quick)
    assert len(rows) == 9
    md = (out / "table4.md").read_text()
    csv = (out / "table4.csv").read_text().splitlines()
    assert len(csv) == 1 + 2 * 9  # ours and the paper's row per case
    assert "QUICK MODE" in md and md.count("(paper)") == 9
    assert "Fail (t = 10 s)" in md  # the paper's failures are reproduced as the paper's values


def test_a_failing_case_is_reported_as_fail(tmp_path):
    study = tmp_path / "mini.yaml"
    study.write_text(
        """
name: mini
quick_duration: 0.3
cases:
  - name: ok_case
    robot_label: BMArm
    trajectory_label: Star
    scenario: bmarm_star_twisted_avoid
    trajectory: {shape: star, duration: 5.0, plane: xz}
  - name: failing_case
    robot_label: BMArm
    trajectory_label: Star (impossible bound)
    scenario: bmarm_star_twisted_avoid
    max_tracking_error: 1.0e-7
    trajectory: {shape: star, duration: 5.0, plane: xz}
"""
    )
    rows = run_study(study, tmp_path / "out", quick=True)
    assert rows[0]["before"]["status"] == "ok"
    assert rows[1]["before"]["status"].startswith("Fail (t = ")
    assert rows[1]["after"]["status"].startswith("Fail")
    assert "Fail (t = " in (tmp_path / "out" / "table4.md").read_text()


def test_overrides_reach_every_case_and_are_recorded(tmp_path):
    study = load_study("table4")
    for case in study.cases:
        s = case_scenario(study, case, True, ["controller.avoidance_form=caspr"])
        assert s.controller.avoidance_form == "caspr" and s.feedback.mode == "measured", case.name
    mini = tmp_path / "mini.yaml"
    mini.write_text(
        "name: mini\nquick_duration: 0.2\ncases:\n  - name: one\n    robot_label: BMArm\n"
        "    trajectory_label: Star\n    scenario: bmarm_star_twisted_avoid\n"
        "    trajectory: {shape: star, duration: 5.0, plane: xz}\n"
    )
    run_study(mini, tmp_path / "out", quick=True, overrides=["controller.avoidance_form=caspr"])
    assert "Overrides: controller.avoidance_form=caspr." in (tmp_path / "out" / "table4.md").read_text()
    report = (tmp_path / "out" / "one" / "ilc.json").read_text()
    assert '"avoidance_form": "caspr"' in report
