"""The HTML pages in a real browser (headless Chromium): the scene is drawn, playback moves it.

Skipped without Chromium, unless ``DRAKE_CABLE_REQUIRE_BROWSER=1`` (set by ``.ci/run``, which
installs Debian's ``chromium``): then a missing browser fails. Every browser call has one
generous timeout (180 s) and no test judges wall-clock time; the pages run on Chromium's virtual
clock (``--virtual-time-budget``), so playback advances the same on a slow machine.

Colour checks compare a screenshot of the scene with one of an empty scene (same page, same
camera, no layers; the backdrop is a gradient with a grid): the robot's and the cables' own
colours must appear in the first and not in the second.
"""

import copy
import os

import numpy as np
import pytest
from matplotlib.image import imread

from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario
from drake_cable.visualization import browser
from drake_cable.visualization.html import robot_document, write_html
from drake_cable.visualization.palette import ROBOT_COLORS, cable_color, hex_to_rgb, tension_rgb
from drake_cable.visualization.run_frames import frame_ticks
from drake_cable.visualization.scene import robot_geometry, robot_layout

# The browser draws the same pages under any Python: the newest-Python CI pass leaves these out.
pytestmark = pytest.mark.slow

REQUIRED = os.environ.get("DRAKE_CABLE_REQUIRE_BROWSER") == "1"
SIZE = (1000, 700)
SCENE_ONLY = "ui=0&play=0"  # panels hidden: only the canvas is compared


@pytest.fixture(scope="module", autouse=True)
def chromium():
    path = browser.find_browser()
    if path is None:
        message = "no Chromium found (Debian: apt-get install chromium)"
        if REQUIRED:
            pytest.fail(f"DRAKE_CABLE_REQUIRE_BROWSER=1: {message}")
        pytest.skip(message + "; DRAKE_CABLE_REQUIRE_BROWSER=1 makes this a failure")
    return path


def rgb_image(path) -> np.ndarray:
    return imread(path)[..., :3] * 255.0


def near(image: np.ndarray, rgb01, tol: float = 30.0) -> np.ndarray:
    return np.linalg.norm(image - 255.0 * np.asarray(rgb01), axis=-1) < tol


def count(image, color) -> int:
    return int(near(image, hex_to_rgb(color)).sum())


def empty_page(document: dict, path):
    empty = copy.deepcopy(document)
    empty["layers"], empty["legend"] = [], []
    return write_html(empty, path)


@pytest.fixture(scope="module")
def spiderarm_pages(robots, tmp_path_factory):
    robot = robots["spiderarm"]
    layout = robot_layout(robot)
    doc = robot_document(layout, robot_geometry(robot, layout, robot.q_initial))
    out = tmp_path_factory.mktemp("browser_show")
    return robot, write_html(doc, out / "spiderarm.html"), empty_page(doc, out / "empty.html")


def test_robot_page_draws_the_robot_and_every_cable(spiderarm_pages, tmp_path):
    robot, page, empty = spiderarm_pages
    shot = rgb_image(browser.screenshot(page, tmp_path / "robot.png", fragment=SCENE_ONLY, size=SIZE))
    blank = rgb_image(browser.screenshot(empty, tmp_path / "empty.png", fragment=SCENE_ONLY, size=SIZE))
    assert shot.shape == blank.shape == (SIZE[1], SIZE[0], 3)
    for kind, least in (("link", 300), ("joint", 100), ("operational", 15), ("world_point", 50)):
        assert count(blank, ROBOT_COLORS[kind]) < 5, kind
        assert count(shot, ROBOT_COLORS[kind]) > least, kind
    for c, name in enumerate(robot.cable_names):
        assert count(blank, cable_color(c)) < 5, name
        assert count(shot, cable_color(c)) > 60, name


def test_robot_page_scene_graph_holds_every_cable_line(spiderarm_pages):
    robot, page, _ = spiderarm_pages
    drawn = browser.probe(page, fragment="play=0", size=SIZE)["drawn"]
    terms = robot.tick_terms(robot.q_initial, np.zeros(robot.n))
    assert drawn["cables"] == len(terms.segment_cable) == 8
    assert drawn["links"] == len(robot.link_segment_bodies) == 7
    assert drawn["pulley_wheels"] == drawn["pulley_wraps"] == 8
    assert drawn["world_points"] == 8 and drawn["op_point"] == 1 and drawn["op_frame"] == 3


@pytest.fixture(scope="module")
def star_run(tmp_path_factory):
    s = load_scenario("bmarm_star")
    s.duration = 2.0
    out = tmp_path_factory.mktemp("browser_run")
    return run_scenario(s, out_dir=out), out / "animation.html"


def test_playback_moves_the_robot(star_run):
    result, page = star_run
    still = browser.probe(page, fragment="t=0&play=0", size=SIZE)
    assert still["frame"] == 0 and not still["playing"]
    played = browser.probe(page, fragment="t=0&play=1", size=SIZE, budget_ms=1500)
    assert 1.0 <= played["t"] <= 2.0 and played["frame"] > 0  # 1.5 s of virtual time at 1×
    assert played["drawn"]["travelled"] == played["frame"]  # the path grows with the playback
    moved = np.hypot(*np.subtract(played["op_px"], still["op_px"]))
    assert moved > 5, (still["op_px"], played["op_px"])


def test_run_page_draws_the_tension_colours_at_two_times(star_run, robots, tmp_path):
    result, page = star_run
    robot = robots["bmarm"]
    tr = result.trace
    ticks = frame_ticks(tr["t"])
    a_min, a_max = robot.actuation_bounds()
    shots = {}
    for t in (0.2, 1.6):
        shot = rgb_image(
            browser.screenshot(page, tmp_path / f"t{t}.png", fragment=f"t={t}&{SCENE_ONLY}", size=SIZE)
        )
        k = ticks[np.searchsorted(tr["t"][ticks], t + 1e-9) - 1]  # the last frame at or before t
        fraction = (tr["a"][k, : robot.m] - a_min[: robot.m]) / (a_max[: robot.m] - a_min[: robot.m])
        for c in range(robot.m):
            assert near(shot, tension_rgb(fraction[c]), tol=12).sum() > 40, (t, robot.cable_names[c])
        shots[t] = near(shot, hex_to_rgb(ROBOT_COLORS["link"]))
        assert shots[t].sum() > 200
    changed = np.logical_xor(shots[0.2], shots[1.6]).sum()
    assert changed > 100  # the links are drawn elsewhere at the two times
