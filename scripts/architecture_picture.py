"""Draw docs/architecture.png: the package's layers and the station's port contract.

    python scripts/architecture_picture.py [--out docs/architecture.png]

The layers are read from ``tests/test_architecture.py`` (``LAYERS``, the list the test enforces),
the station's ports from a built station of each kind (``fastkit_helix`` (a hybrid robot) with measured
feedback for simulation, ``bmarm_helix_hardware`` on an in-process emulated arm for hardware), so the picture
shows what the code is. The layer table of docs/architecture.md is checked against the same list
by ``tests/test_docs_architecture.py``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from drake_cable.emulator.in_process import emulated_arm  # noqa: E402
from drake_cable.model.robot import load_robot  # noqa: E402
from drake_cable.scenario import load_scenario  # noqa: E402
from drake_cable.station import make_station  # noqa: E402
from tests.test_architecture import LAYERS  # noqa: E402

#: What each layer is, bottom to top (the comments of LAYERS, shortened for the picture).
LAYER_ROLES = [
    "base utilities",
    "untrusted input (caps, safe YAML/JSON); output sets written whole",
    "settings (dataclasses + checks)",
    "scenario files, the robot, the wire protocol",
    "references; the math of one tick",
    "analysis, pictures; LeafSystems; the emulated arm; first-run paths",
    "one station; what a hardware run adds",
    "the loop around either station",
    "one run loop",
    "a run's files",
    "runs, the ILC, a first run on any model",
    "studies, benchmarks",
    "how the command line reports errors",
    "the command line's arguments",
    "the command line",
]


def station_ports() -> dict[str, tuple[list[str], list[str]]]:
    """The input and output port names of each kind of station, from built stations."""
    ports = {}
    sim = load_scenario("fastkit_helix")  # a hybrid robot: cables and a motor-driven joint
    sim.feedback.mode = "measured"
    robot = load_robot(sim.robot)
    station = make_station(sim, robot, robot.q_initial)
    ports["simulation"] = _names(station.diagram)
    hw = load_scenario("bmarm_helix_hardware")
    arm_robot = load_robot(hw.robot)
    with emulated_arm(hw, lockstep=True) as arm:
        station = make_station(hw, arm_robot, arm_robot.q_initial, transport=arm.transport, clock=arm.clock)
        ports["hardware"] = _names(station.diagram)
        station.close()
    return ports


def _names(diagram) -> tuple[list[str], list[str]]:
    inputs = [diagram.get_input_port(i).get_name() for i in range(diagram.num_input_ports())]
    outputs = [diagram.get_output_port(i).get_name() for i in range(diagram.num_output_ports())]
    return inputs, outputs


def box(ax, x, y, w, h, text, color, size=9, weight="normal"):
    ax.add_patch(
        FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.01,rounding_size=0.015", fc=color, ec="#444")
    )
    ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=size, weight=weight, wrap=True)


def arrow(ax, a, b, text="", color="#333", style="-|>", rad=0.0, size=8, offset=(0, 0.012)):
    ax.add_patch(
        FancyArrowPatch(
            a, b, arrowstyle=style, mutation_scale=12, color=color, connectionstyle=f"arc3,rad={rad}"
        )
    )
    if text:
        mx, my = (a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1]
        ax.text(mx, my, text, ha="center", va="bottom", fontsize=size, color=color)


def draw_layers(ax) -> None:
    ax.set_title("Layers: each imports only those below it (tests/test_architecture.py)", fontsize=11)
    n = len(LAYERS)
    h = 0.9 / n
    for i, (names, role) in enumerate(zip(LAYERS, LAYER_ROLES, strict=True)):
        y = 0.03 + i * h
        shade = 0.93 - 0.35 * i / (n - 1)
        color = (shade, shade + 0.03 if shade < 0.97 else shade, 1.0)
        box(ax, 0.02, y + 0.006, 0.9, h - 0.012, "", color)
        ax.text(0.04, y + h / 2, f"{i}", ha="left", va="center", fontsize=9, color="#555")
        ax.text(
            0.09, y + h / 2 + 0.012, "  ".join(names), ha="left", va="center", fontsize=9.5, weight="bold"
        )
        ax.text(0.09, y + h / 2 - 0.017, role, ha="left", va="center", fontsize=8, color="#333")
    arrow(ax, (0.975, 0.9), (0.975, 0.06), style="-|>", color="#888")
    ax.text(0.985, 0.5, "imports", rotation=90, ha="left", va="center", fontsize=8, color="#888")


def draw_loop(ax, ports) -> None:
    ax.set_title("The closed loop around one station (closed_loop.py, station.py)", fontsize=11)
    box(ax, 0.02, 0.78, 0.22, 0.1, "TrajectorySource\n(trajectories/)", "#fde9c9")
    box(ax, 0.36, 0.78, 0.26, 0.1, "ReactiveController\n(control/: one tick, eqs. 9-26)", "#d9ecd0")
    box(ax, 0.70, 0.58, 0.28, 0.1, "ForwardKinematicsEstimator\n(measured feedback, eq. 27)", "#e3dcf2")
    arrow(ax, (0.24, 0.83), (0.36, 0.83), "x_d, ẋ_d, ẍ_d")
    # the station
    ax.add_patch(
        FancyBboxPatch((0.05, 0.04), 0.9, 0.46, boxstyle="round,pad=0.01", fc="#f4f4f4", ec="#222", lw=1.5)
    )
    ax.text(0.5, 0.47, "Station (one port contract)", ha="center", fontsize=10.5, weight="bold")
    sim_in, sim_out = ports["simulation"]
    hw_in, hw_out = ports["hardware"]
    box(
        ax,
        0.08,
        0.07,
        0.4,
        0.31,
        "SIMULATION\nCableActuation → MultibodyPlant\n→ CableLengthSensor, JointEncoders\n\n"
        f"in:  {', '.join(sim_in)}\nout: {_wrap(sim_out)}",
        "#dbe9f6",
        size=9,
    )
    box(
        ax,
        0.52,
        0.07,
        0.4,
        0.31,
        "HARDWARE\nHardwareInterface ⇄ link (serial / LCM)\n⇄ the arm (or the emulated arm)\n\n"
        f"in:  {', '.join(hw_in)}\nout: {_wrap(hw_out)}",
        "#f6dede",
        size=9,
    )
    arrow(ax, (0.49, 0.78), (0.49, 0.5), "actuation a* = [f; τ]", offset=(0.11, 0))
    arrow(ax, (0.84, 0.5), (0.84, 0.58), "lengths, encoders", offset=(-0.1, -0.02))
    arrow(ax, (0.84, 0.68), (0.62, 0.8), "state_estimate [q; q̇]", rad=0.2, offset=(0.06, 0.03))
    arrow(
        ax, (0.2, 0.5), (0.38, 0.78), "state (simulation,\ntrue-state feedback)", rad=-0.25, offset=(-0.1, 0)
    )
    ax.text(
        0.5,
        0.005,
        "run_loop.py advances either diagram tick by tick; where the station is hardware it also keeps real time",
        ha="center",
        fontsize=8,
        color="#333",
    )


def _wrap(names: list[str]) -> str:
    """Port names, three to a line."""
    lines = [", ".join(names[i : i + 3]) for i in range(0, len(names), 3)]
    return ",\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "architecture.png")
    args = parser.parse_args(argv)
    fig, (left, right) = plt.subplots(1, 2, figsize=(16, 8), gridspec_kw={"width_ratios": [1, 1.15]})
    for ax in (left, right):
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.axis("off")
    draw_layers(left)
    draw_loop(right, station_ports())
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
