"""``bench controller``: per run, the tick against its floor and the run against the bare plant,
and the ranges over runs."""

import numpy as np

from drake_cable.bench.controller import bench_controller, summarize_controller


def test_bench_controller_reports_the_goal_ratios():
    rows = bench_controller(repeats=2, duration=0.2, scenarios={"bmarm": "bmarm_star_twisted_avoid"})
    assert len(rows) == 2
    for row in rows:
        tick, floor = row["tick_ms"][0], row["floor_ms"][0]
        drake, daqp = row["floor_drake_ms"][0], row["floor_daqp_ms"][0]
        assert all(np.isfinite(x) and x > 0.0 for x in (tick, floor, drake, daqp))
        assert (
            float(row["tick_over_floor"]) == round(tick / floor, 2)
            or abs(float(row["tick_over_floor"]) - tick / floor) < 0.006
        )
        assert float(row["rollout_over_bare"]) > 0.0
    summary = summarize_controller(rows)
    assert [s["robot"] for s in summary] == ["bmarm"]
    assert summary[0]["runs"] == 2
    lo = min(float(r["tick_over_floor"]) for r in rows)
    assert summary[0]["tick_over_floor"].startswith(f"{lo:.3g}")


def test_the_rollouts_parts_add_up_to_the_rollout():
    rows = bench_controller(repeats=1, duration=0.2, scenarios={"bmarm": "bmarm_star"})
    (row,) = rows
    cables, ticks, rest = float(row["cables_s"]), float(row["ticks_s"]), float(row["rest_s"])
    bare, rollout = float(row["bare_plant_s"]), float(row["rollout_s"])
    assert ticks > 0.0
    # the parts are differences of separately rounded figures (3 decimals each)
    assert abs(bare + cables + ticks + rest - rollout) < 5e-3
    summary = summarize_controller(rows)[0]
    assert {"cables_s", "ticks_s", "rest_s"} <= set(summary)
