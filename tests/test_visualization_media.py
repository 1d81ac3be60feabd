"""The files of `drake-cable show` and of every run (animation.html), through the API and the CLI."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from drake_cable import outputs, runner
from drake_cable.cli import main
from drake_cable.run_loop import RunResult
from drake_cable.scenario import load_scenario
from drake_cable.visualization.media import show_robot

DATA = re.compile(r'<script type="application/json" id="scene-data">(.*?)</script>', re.S)


def page_document(path) -> dict:
    return json.loads(DATA.search(path.read_text()).group(1))


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar", "branching"])
def test_show_writes_a_picture_and_a_page_of_any_model(name, robots, branching, tmp_path):
    robot = branching if name == "branching" else robots[name]
    png, page = show_robot(robot, tmp_path)
    assert png.name == f"{robot.name}.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 20_000
    doc = page_document(page)
    assert doc["title"] == robot.name and doc["frames"] == 1
    assert "q = [" in doc["subtitle"]


def test_iframe_holds_the_whole_page(robots, tmp_path):
    import html

    from drake_cable.visualization.media import iframe_html

    (page,) = show_robot(robots["bmarm"], tmp_path, png=False)
    frame = iframe_html(page, height_px=400)
    srcdoc = re.search(r'srcdoc="([^"]*)"', frame).group(1)
    assert html.unescape(srcdoc) == page.read_text() and "height: 400px" in frame


def test_show_command(tmp_path, capsys):
    from tests.conftest import TEST_MODELS

    assert main(["show", "bmarm", "--q", "0.1", "0.2", "0", "-0.4", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "bmarm.png").is_file() and (tmp_path / "bmarm.html").is_file()
    assert "q = [0.1, 0.2, 0, -0.4]" in page_document(tmp_path / "bmarm.html")["subtitle"]
    assert main(["show", str(TEST_MODELS / "branching.yaml"), "--out", str(tmp_path), "--no-html"]) == 0
    assert (tmp_path / "branching.png").is_file() and not (tmp_path / "branching.html").exists()
    assert main(["show", "bmarm", "--q", "1", "2", "--out", str(tmp_path / "bad")]) == 2
    assert "--q needs 4 values" in capsys.readouterr().err


def test_runs_write_the_animation_unless_told_not_to(tmp_path, capsys):
    args = ["run", "bmarm_star", "--duration", "0.3", "--no-progress", "--out"]
    assert main([*args, str(tmp_path / "on")]) == 0
    doc = page_document(tmp_path / "on" / "animation.html")
    assert doc["title"] == "bmarm_star" and doc["frames"] == 9 and doc["timeline"]["failure"] is None
    assert "animation.html" in capsys.readouterr().out
    assert main([*args, str(tmp_path / "off"), "--no-animation"]) == 0
    assert not (tmp_path / "off" / "animation.html").exists()
    assert (tmp_path / "off" / "trace.npz").is_file()


def test_a_failing_animation_keeps_the_run_results(robots, tmp_path, monkeypatch):
    s = load_scenario("bmarm_star")
    s.duration = 0.2
    result = runner.run_scenario(s)

    def broken(*args, **kwargs):
        raise RuntimeError("no animation today")

    monkeypatch.setattr(outputs, "write_run_animation", broken)
    out = outputs.write_run(RunResult(result.summary, result.trace), tmp_path, s, robots["bmarm"])
    assert (out / "animation_error.txt").read_text() == "RuntimeError: no animation today\n"
    assert not (out / "animation.html").exists()
    for name in ("summary.json", "trace.npz", "tracking.png"):
        assert (out / name).is_file(), name
    monkeypatch.undo()
    outputs.write_run(RunResult(result.summary, result.trace), tmp_path, s, robots["bmarm"])
    assert (out / "animation.html").is_file() and not (out / "animation_error.txt").exists()


def test_a_failed_run_is_animated_to_its_failure(tmp_path):
    s = load_scenario("bmarm_star")
    s.duration = 1.0
    s.simulation.max_tracking_error = 1e-4  # fails within the first few ticks
    result = runner.run_scenario(s, out_dir=tmp_path)
    assert not result.success
    doc = page_document(tmp_path / "animation.html")
    failure = doc["timeline"]["failure"]
    assert failure["t"] == pytest.approx(result.summary["failure_time"])
    assert "tracking error" in failure["reason"]
    assert doc["timeline"]["duration"] == 1.0  # the slider's scale: the planned run
    assert np.isclose(doc["timeline"]["traced"], len(result.trace["t"]) * 0.01)  # where it stopped
    assert "failed at t = " in doc["subtitle"] and "of 1 s" in doc["subtitle"]


@pytest.mark.slow
def test_ilc_animates_the_best_rollout_only(tmp_path):
    args = ["ilc", "bmarm_star", "--iterations", "1", "--duration", "0.2", "--no-progress"]
    args += ["--set", "theta.beta=0.01", "--set", "ilc.optimizer=pattern_search", "--out"]
    assert main([*args, str(tmp_path / "on")]) == 0
    assert page_document(tmp_path / "on" / "rollout_best" / "animation.html")["frames"] == 6
    assert not (tmp_path / "on" / "rollout_theta0" / "animation.html").exists()
    assert main([*args, str(tmp_path / "off"), "--no-animation"]) == 0
    assert not (tmp_path / "off" / "rollout_best" / "animation.html").exists()
    assert (tmp_path / "off" / "rollout_best" / "trace.npz").is_file()


def test_study_passes_no_animation_to_its_cases(tmp_path, monkeypatch):
    import drake_cable.cli as cli

    seen = {}

    def fake_run_study(*args, **kwargs):
        seen.update(kwargs)
        return []

    monkeypatch.setattr(cli, "run_study", fake_run_study)
    assert main(["study", "table4", "--out", str(tmp_path), "--no-animation", "--no-progress"]) == 0
    assert seen["animation"] is False


SHIPPED = sorted(
    p.stem for p in (Path(__file__).resolve().parents[1] / "diagrams").glob("*.yaml") if p.stem != "table4"
)


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_scenario_is_animated(name, tmp_path):
    args = ["run", name, "--duration", "0.3", "--no-progress", "--out", str(tmp_path)]
    rc = main(args + (["--emulate"] if name.endswith("_hardware") else []))
    assert rc in (0, 1)  # 1: the run failed, a result like any other
    doc = page_document(tmp_path / "animation.html")
    assert doc["title"] == name and doc["frames"] >= 9
    assert not (tmp_path / "animation_error.txt").exists()
