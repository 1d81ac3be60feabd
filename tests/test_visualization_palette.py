"""Colours: distinct robot and cable colours, the tension scale."""

import itertools

import numpy as np
import pytest

from drake_cable.visualization.palette import (
    CABLE_PALETTE,
    ROBOT_COLORS,
    TENSION_STOPS,
    hex_to_rgb,
    tension_fraction,
    tension_rgb,
)


def distance(a, b):
    return 255 * np.linalg.norm(hex_to_rgb(a) - hex_to_rgb(b))


@pytest.mark.parametrize("kind", ["link", "joint", "operational", "frame_x", "frame_y", "frame_z"])
def test_robot_colours_are_far_from_every_cable_colour(kind):
    # the browser test tells the robot from the cables by colour
    assert min(distance(ROBOT_COLORS[kind], c) for c in CABLE_PALETTE[:9]) > 40


def test_cable_colours_differ():
    assert min(distance(a, b) for a, b in itertools.combinations(CABLE_PALETTE, 2)) > 20
    assert len(set(CABLE_PALETTE)) == len(CABLE_PALETTE)


def test_tension_fraction_against_bounds():
    f_min, f_max = np.array([10.0, 0.0, 5.0]), np.array([80.0, np.inf, 5.0])
    f = np.array([[10.0, 2.0, 5.0], [45.0, 8.0, 5.0], [90.0, 4.0, 5.0], [0.0, 0.0, 5.0]])
    s = tension_fraction(f, f_min, f_max)
    np.testing.assert_allclose(s[:, 0], [0.0, 0.5, 1.0, 0.0])  # clipped at both ends
    np.testing.assert_allclose(s[:, 1], [0.25, 1.0, 0.5, 0.0])  # unbounded: largest tension seen
    np.testing.assert_allclose(s[:, 2], 0.5)  # an empty range


def test_tension_colours_interpolate_the_stops():
    for s, color in TENSION_STOPS:
        np.testing.assert_allclose(tension_rgb(s), hex_to_rgb(color))
    mid = tension_rgb(0.25)
    np.testing.assert_allclose(mid, 0.5 * (hex_to_rgb(TENSION_STOPS[0][1]) + hex_to_rgb(TENSION_STOPS[1][1])))
    assert tension_rgb(np.zeros((4, 3))).shape == (4, 3, 3)
