"""PNG pictures: the robot's and the cables' colours are drawn, in every view."""

import numpy as np
import pytest
from matplotlib.image import imread

from drake_cable.visualization.layers import CABLE_LAYERS, robot_layers
from drake_cable.visualization.palette import ROBOT_COLORS, cable_color, hex_to_rgb
from drake_cable.visualization.picture import render_layers_png, render_robot_png
from drake_cable.visualization.scene import robot_geometry, robot_layout, scene_bounds


def pixels_near(image: np.ndarray, color: str, tol: float = 30.0) -> int:
    """Pixels within ``tol`` (0-255 RGB distance) of ``color``."""
    rgb = image[..., :3] * 255 if image.dtype != np.uint8 else image[..., :3].astype(float)
    return int((np.linalg.norm(rgb - 255 * hex_to_rgb(color), axis=-1) < tol).sum())


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_picture_shows_links_joints_and_every_cable(name, robots, tmp_path):
    robot = robots[name]
    layout = robot_layout(robot)
    g = robot_geometry(robot, layout, robot.q_initial)
    image = imread(render_robot_png(layout, g, tmp_path / "robot.png"))
    assert image.shape[1] == 1430  # 13 in at 110 dpi
    assert pixels_near(image, ROBOT_COLORS["link"]) > 500
    assert pixels_near(image, ROBOT_COLORS["joint"]) > 100
    assert pixels_near(image, ROBOT_COLORS["operational"]) > 30
    for c in range(robot.m):
        assert pixels_near(image, cable_color(c)) > 150, robot.cable_names[c]


def test_without_the_cable_layers_their_colours_are_gone(robots, tmp_path):
    robot = robots["bmarm"]
    layout = robot_layout(robot)
    g = robot_geometry(robot, layout, robot.q_initial)
    layers = [layer for layer in robot_layers(layout, g) if layer.id not in CABLE_LAYERS]
    image = imread(render_layers_png(layers, scene_bounds(layout, g), tmp_path / "bare.png", title="bare"))
    assert pixels_near(image, ROBOT_COLORS["link"]) > 500
    for c in range(robot.m):  # no legend rows either: no cables were given
        assert pixels_near(image, cable_color(c)) < 10, robot.cable_names[c]
