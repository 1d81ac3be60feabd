"""Animation frames of a run: subsampling, avoidance and failure moments, paths."""

import dataclasses

import numpy as np
import pytest

from drake_cable.runner import run_scenario
from drake_cable.scenario import load_scenario
from drake_cable.visualization.run_frames import (
    AVOIDANCE_WEIGHT,
    MAX_FPS,
    active_avoidance,
    frame_ticks,
    intervals,
    reference_positions,
    run_frames,
)
from drake_cable.visualization.scene import robot_geometry, robot_layout


@pytest.fixture(scope="module")
def rose_run():
    s = load_scenario("spiderarm_rose")
    s.duration = 0.6
    return run_scenario(s)


@pytest.mark.parametrize("rate", [100.0, 200.0, 20.0])
def test_frames_are_at_most_30_per_second_with_first_and_last_tick(rate):
    t = np.arange(0, 503) / rate
    ticks = frame_ticks(t)
    assert ticks[0] == 0 and ticks[-1] == len(t) - 1
    steps = np.diff(t[ticks])
    assert np.all(steps[:-1] >= 1.0 / MAX_FPS - 1e-12)  # the last step may be shorter
    assert len(ticks) >= t[-1] * min(rate, MAX_FPS) * 0.7
    assert len(frame_ticks(t[:1])) == 1 and len(frame_ticks(t[:0])) == 0


def test_active_avoidance_is_hard_rows_or_a_large_interference_weight():
    names = ["status", "interference_weight", "hard_rows_active"]
    diag = np.array([[0, 0.0, 0], [0, 0.2, 1], [0, AVOIDANCE_WEIGHT + 0.1, 0], [0, np.nan, 0], [0, 0.4, 0]])
    np.testing.assert_array_equal(active_avoidance(diag, names), [False, True, True, False, False])
    assert not active_avoidance(diag[:, :1], names[:1]).any()  # older traces without the columns


def test_intervals_of_flagged_ticks():
    t = np.arange(10) * 0.1
    flags = np.array([0, 1, 1, 0, 0, 0, 1, 0, 1, 1], dtype=bool)
    got = intervals(t, flags)
    np.testing.assert_allclose(got, [(0.1, 0.3), (0.6, 0.7), (0.8, 1.0)])
    assert intervals(t, np.zeros(10, dtype=bool)) == []


def test_reference_of_a_partial_position_space_keeps_the_travelled_axes(robots):
    layout = dataclasses.replace(robot_layout(robots["bmarm"]), operational_axes="xz")  # a planar task
    travelled = np.arange(12.0).reshape(4, 3)
    x_d = -np.ones((4, len(layout.operational_axes)))
    ref = reference_positions(layout, x_d, travelled)
    axes = ["xyz".index(a) for a in layout.operational_axes]
    free = [k for k in range(3) if k not in axes]
    np.testing.assert_array_equal(ref[:, axes], -1.0)
    np.testing.assert_array_equal(ref[:, free], travelled[:, free])


def test_run_frames_follow_the_trace(rose_run, robots):
    robot = robots["spiderarm"]
    layout = robot_layout(robot)
    tr = rose_run.trace
    frames = run_frames(robot, layout, tr, rose_run.summary)
    np.testing.assert_array_equal(frames.t, tr["t"][frames.ticks])
    one = robot_geometry(robot, layout, tr["q"][frames.ticks[-1]])
    np.testing.assert_allclose(frames.geometry.cable_segments[-1], one.cable_segments[0])
    np.testing.assert_allclose(frames.reference_path, tr["x_d"][frames.ticks, :3])  # pose space
    np.testing.assert_allclose(frames.travelled_path, tr["x"][frames.ticks, :3], atol=1e-12)
    assert frames.tension_fraction.shape == (len(frames.ticks), robot.m)
    assert np.all((frames.tension_fraction >= 0) & (frames.tension_fraction <= 1))
    assert frames.success and frames.failure_time is None
    assert {"error", "delta_min", "manipulability"} <= set(frames.readouts)
    assert frames.duration == pytest.approx(0.6)


def test_a_failure_is_carried_into_the_frames(rose_run, robots):
    robot = robots["spiderarm"]
    summary = dict(rose_run.summary, success=False, failure_time=0.5, failure_reason="test failure")
    frames = run_frames(robot, robot_layout(robot), rose_run.trace, summary)
    assert not frames.success and frames.failure_time == 0.5 and frames.failure_reason == "test failure"
