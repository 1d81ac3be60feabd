"""Write the tables of docs/performance.md that come from the code and the models.

    python scripts/performance_tables.py            # the robots table (from the models)
    python scripts/performance_tables.py --measure  # also the controller table (bench controller)
    python scripts/performance_tables.py --check    # exit 1 if the robots table is stale

Each table sits between ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->`` markers; the rest of
the page is left alone. The robots table (joints n, cables m, motors p, operational rows r) is
read from the models the benchmark scenarios load, so that the page cannot call a robot by the
wrong size. The controller table is a measurement: it is rewritten only with ``--measure``
(3 runs per robot, ranges over the runs, with the machine's loop-speed figure).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_cable.bench import CONTROLLER_SCENARIOS, bench_controller, loop_speed_figure, summarize_controller
from drake_cable.model.robot import load_robot
from drake_cable.scenario import load_scenario

PAGE = Path(__file__).resolve().parents[1] / "docs" / "performance.md"

#: Display names of the benchmark robots.
NAMES = {"bmarm": "BMArm", "spiderarm": "SpiderArm", "fastkit_planar": "FASTKIT"}


def robot_sizes() -> dict[str, dict]:
    """Per benchmark robot: its scenario and the model's n, m, p, r."""
    out = {}
    for key, scenario_name in CONTROLLER_SCENARIOS.items():
        robot = load_robot(load_scenario(scenario_name).robot_path())
        out[key] = {"scenario": scenario_name, "n": robot.n, "m": robot.m, "p": robot.p, "r": robot.r}
    return out


def robots_table() -> str:
    """The markdown table of the benchmark robots' sizes."""
    lines = [
        "| robot | joints n (DoF) | cables m | joint motors p | operational rows r | benchmark scenario |",
        "|---|---|---|---|---|---|",
    ]
    for key, s in robot_sizes().items():
        lines.append(
            f"| {NAMES.get(key, key)} | {s['n']} | {s['m']} | {s['p']} | {s['r']} | `{s['scenario']}` |"
        )
    return "\n".join(lines)


def controller_table(repeats: int = 3) -> str:
    """``bench controller`` with ``repeats`` runs per robot, as a markdown table of ranges."""
    before = loop_speed_figure()
    rows = summarize_controller(bench_controller(repeats=repeats))
    after = loop_speed_figure()
    lines = [
        "| robot | runs | tick p50 [ms] | floor p50 [ms] | tick ÷ floor | rollout [s] | bare plant [s] | rollout ÷ bare plant | cables [s] | ticks [s] | rest [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {NAMES.get(r['robot'], r['robot'])} | {r['runs']} | {r['tick_p50_ms']} | {r['floor_p50_ms']} | "
            f"{r['tick_over_floor']} | {r['rollout_s']} | {r['bare_plant_s']} | {r['rollout_over_bare']} | "
            f"{r['cables_s']} | {r['ticks_s']} | {r['rest_s']} |"
        )
    lines.append("")
    lines.append(f"Loop-speed figure (10 M additions): {before:.2f} s before, {after:.2f} s after.")
    return "\n".join(lines)


def replace_between(text: str, name: str, body: str) -> str:
    """``text`` with the lines between ``<!-- name:begin -->`` and ``<!-- name:end -->`` set to
    ``body`` (a ``ValueError`` naming the marker if either is missing)."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    if begin not in text or end not in text:
        raise ValueError(f"{PAGE.name}: marker {begin} or {end} missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{body}\n{end}{tail}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--measure", action="store_true", help="also run bench controller (minutes)")
    parser.add_argument("--check", action="store_true", help="exit 1 if the robots table is stale")
    args = parser.parse_args(argv)
    text = PAGE.read_text()
    new = replace_between(text, "robots", robots_table())
    if args.check:
        if new != text:
            print(f"{PAGE}: the robots table is stale; run scripts/performance_tables.py", file=sys.stderr)
            return 1
        return 0
    if args.measure:
        new = replace_between(new, "controller", controller_table())
    PAGE.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
