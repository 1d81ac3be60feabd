"""Drawing layers: one list of primitives for the HTML viewer and the PNG renderer."""

import numpy as np
import pytest

from drake_cable.visualization.layers import (
    CABLE_LAYERS,
    layer_polylines,
    legend_entries,
    marker_length,
    robot_layers,
    run_path_layers,
)
from drake_cable.visualization.run_frames import run_frames
from drake_cable.visualization.scene import robot_geometry, robot_layout


def layers_of(robot, q=None):
    layout = robot_layout(robot)
    g = robot_geometry(robot, layout, robot.q_initial if q is None else q)
    return layout, g, {layer.id: layer for layer in robot_layers(layout, g)}


@pytest.mark.parametrize("name", ["bmarm", "spiderarm", "fastkit_planar"])
def test_layers_hold_every_element_of_the_robot(name, robots):
    robot = robots[name]
    layout, g, layers = layers_of(robot)
    terms = robot.tick_terms(robot.q_initial, np.zeros(robot.n))
    assert layers["cables"].n == len(terms.segment_cable)
    assert layers["links"].n == len(robot.link_segment_bodies)
    assert layers["joints"].n == int(layout.coordinate_revolute.sum())
    assert layers["joint_axes"].n + layers["joint_slides"].n == robot.n
    assert layers["op_point"].n == 1 and layers["op_frame"].n == 3
    assert layers["world_points"].n == len(layout.world_points)
    assert ("pulley_wheels" in layers) == bool(layout.pulleys)
    np.testing.assert_array_equal(layers["cables"].arrays["xyz"], g.cable_segments)
    # Joint axes start at the joint points, one marker length (60 %) long.
    axes = layers["joint_axes"].arrays["xyz"][0]
    length = np.linalg.norm(axes[:, 1] - axes[:, 0], axis=1)
    np.testing.assert_allclose(length, 0.6 * marker_length(layout, g))
    colors = layers["cables"].item_colors()
    assert len(set(colors)) == robot.m  # one colour per cable


def test_pulley_arcs_run_from_the_entry_point_to_the_leaving_point(robots):
    robot = robots["spiderarm"]
    layout, g, layers = layers_of(robot)
    wraps = layer_polylines(layers["pulley_wraps"], 0)
    wheels = layer_polylines(layers["pulley_wheels"], 0)
    assert len(wraps) == len(wheels) == len(layout.pulleys) == 8
    for i, p in enumerate(layout.pulleys):
        A = g.cable_segments[0, layout.segment_cable == p.cable][0, 0]
        np.testing.assert_allclose(wraps[i][0], p.point, atol=1e-12)
        np.testing.assert_allclose(wraps[i][-1], A, atol=1e-12)
        np.testing.assert_allclose(wheels[i][0], wheels[i][-1], atol=1e-12)  # a closed wheel


def test_legend_lists_the_robot_layers_but_not_the_cables(robots):
    _, _, layers = layers_of(robots["spiderarm"])
    entries = legend_entries(list(layers.values()))
    ids = [e["id"] for e in entries]
    assert not set(ids) & set(CABLE_LAYERS)
    assert {"links", "joints", "op_point", "world_points", "pulley_wheels", "op_frame"} <= set(ids)
    symbols = {e["id"]: e["symbol"] for e in entries}
    assert symbols["world_points"] == "square" and symbols["op_frame"] == "triad"
    assert symbols["joint_slides"] == "dash" and symbols["pulley_wheels"] == "ring"


def test_run_layers_carry_tensions_and_paths(robots):
    robot = robots["bmarm"]
    layout = robot_layout(robot)
    K = 40
    t = np.arange(K) * 0.01
    q = robot.q_initial + np.outer(np.linspace(0, 0.2, K), np.ones(robot.n))
    x = np.array([robot.operational_point(qk) for qk in q])
    a = np.tile(np.linspace(10, 80, robot.m), (K, 1))
    names = np.array(["hard_rows_active", "interference_weight"])
    diag = np.zeros((K, 2))
    diag[10:20, 0] = 1
    trace = {"t": t, "q": q, "x": x, "x_d": x + 0.01, "e": 0.01 * np.ones((K, 3)), "a": a}
    trace |= {"diagnostics": diag, "diagnostics_names": names}
    frames = run_frames(robot, layout, trace, {"success": True})
    layers = {layer.id: layer for layer in robot_layers(layout, frames.geometry, frames.tension_fraction)}
    value = layers["cables"].arrays["value"]
    np.testing.assert_allclose(value[0], np.linspace(0, 1, robot.m)[layout.segment_cable])
    reference, travelled = run_path_layers(frames)
    assert reference.dash and travelled.progressive
    np.testing.assert_allclose(travelled.arrays["xyz"], frames.travelled_path)
    flags = travelled.arrays["flags"]
    assert flags.any() and not flags.all() and "avoidance" in travelled.label
    polyline = layer_polylines(travelled, 3)[0]
    assert len(polyline) == 4  # up to the current frame
