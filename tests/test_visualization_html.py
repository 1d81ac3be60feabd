"""Self-contained HTML pages: the document survives the page, nothing reaches the network."""

import json
import re

import numpy as np

from drake_cable.visualization.html import (
    decode,
    document_html,
    encode,
    robot_document,
    run_document,
    write_html,
)
from drake_cable.visualization.run_frames import run_frames
from drake_cable.visualization.scene import robot_geometry, robot_layout

DATA = re.compile(r'<script type="application/json" id="scene-data">(.*?)</script>', re.S)


def page_document(page: str) -> dict:
    return json.loads(DATA.search(page).group(1))


def test_arrays_round_trip_as_float32():
    a = np.linspace(-2, 2, 24).reshape(2, 3, 4)
    np.testing.assert_allclose(decode(encode(a), a.shape), a, atol=1e-6)
    assert decode(encode(np.array([np.nan]))).size == 1


def test_robot_page_holds_the_document(robots, tmp_path):
    robot = robots["spiderarm"]
    layout = robot_layout(robot)
    g = robot_geometry(robot, layout, robot.q_initial)
    doc = robot_document(layout, g, subtitle="a </script><script>alert(1)</script> test")
    path = write_html(doc, tmp_path / "spiderarm.html")
    page = path.read_text()
    back = page_document(page)
    assert back == json.loads(json.dumps(doc))  # the subtitle could not end the script element
    assert page.count("<script") == 2  # the data and the viewer, nothing injected
    cables = next(layer for layer in back["layers"] if layer["id"] == "cables")
    assert cables["n"] == 8 and cables["frames"] == 1
    np.testing.assert_allclose(decode(cables["xyz"], (1, 8, 2, 3)), g.cable_segments, atol=1e-6)
    assert [c["name"] for c in back["cables"]] == robot.cable_names
    assert back["title"] == "spiderarm" and back["frames"] == 1


def test_pages_request_nothing_from_the_network(robots):
    robot = robots["bmarm"]
    layout = robot_layout(robot)
    page = document_html(robot_document(layout, robot_geometry(robot, layout, robot.q_initial)))
    assert "default-src 'none'" in page  # the browser refuses every request
    assert not re.search(
        r"<(script|link|img|iframe|object|embed|source|video|audio)\b[^>]*\s(src|href|data)\s*=", page
    )
    assert not re.search(r"https?://|url\(|@import|fetch\(|XMLHttpRequest|WebSocket", page)


def test_pages_are_ascii_whatever_the_names(robots):
    robot = robots["bmarm"]
    layout = robot_layout(robot)
    doc = robot_document(layout, robot_geometry(robot, layout, robot.q_initial), title="θ ‖e‖ – ×")
    page = document_html(doc)
    assert page.isascii()  # readable under any charset, e.g. inside a notebook's iframe
    assert page_document(page)["title"] == "θ ‖e‖ – ×"
    assert "<title>&#952; &#8214;e&#8214; &#8211; &#215;</title>" in page


def test_run_page_marks_failure_and_avoidance(robots):
    robot = robots["bmarm"]
    layout = robot_layout(robot)
    K = 30
    q = robot.q_initial + np.outer(np.linspace(0, 0.3, K), np.ones(robot.n))
    x = np.array([robot.operational_point(qk) for qk in q])
    diag = np.zeros((K, 1))
    diag[5:9, 0] = 2
    trace = {"t": np.arange(K) * 0.01, "q": q, "x": x, "x_d": x, "e": np.zeros((K, 3))}
    trace |= {
        "a": np.full((K, robot.m), 20.0),
        "diagnostics": diag,
        "diagnostics_names": np.array(["hard_rows_active"]),
    }
    summary = {"success": False, "failure_time": 0.29, "failure_reason": "tracking error 1 m exceeds 0.1 m"}
    frames = run_frames(robot, layout, trace, summary)
    doc = page_document(document_html(run_document(layout, frames, title="t", subtitle="s")))
    assert doc["frames"] == len(frames.t) == 9  # 100 Hz for 0.3 s: every 4th tick plus the last
    tl = doc["timeline"]
    assert tl["failure"] == {"t": 0.29, "reason": summary["failure_reason"]}
    np.testing.assert_allclose(tl["avoidance"], [[0.05, 0.09]])
    assert doc["tension"]["min"] == [10.0] * 6 and doc["tension"]["max"] == [80.0] * 6
    ids = [layer["id"] for layer in doc["layers"]]
    assert ids[:2] == ["reference", "travelled"] and "cables" in ids
    assert [r["id"] for r in doc["readouts"]] == ["error", "hard_rows_active"]
