"""The executors benchmark: a row per executor and worker count, the same records everywhere,
and overheads that add up (the figures themselves depend on the machine: not asserted)."""

import pytest

from drake_cable.bench.executors import bench_executors


@pytest.mark.slow
def test_rows_per_executor_with_the_same_results_and_consistent_overheads():
    rows = bench_executors("bmarm_helix_ilc", rollouts=2, workers=(1,), passes=1, duration=0.2)
    assert [(r["executor"], r["workers"]) for r in rows] == [("serial", 1), ("process", 1), ("dask", 1)]
    assert all(r["same_P"] == "yes" and r["rollouts"] == "1 x 2" for r in rows)
    serial_rollout_ms = float(rows[0]["rollout_ms"])
    for r in rows:
        per_rollout_ms = r["ms_per_rollout"][0]
        assert per_rollout_ms > 0 and float(r["rollouts_per_s"].split()[0]) == pytest.approx(
            1e3 / per_rollout_ms, rel=2e-3
        )
        # overhead = wall per rollout − the serial rollout; outside = wall per rollout − its own rollout
        assert int(r["overhead_ms"]) == pytest.approx(per_rollout_ms - serial_rollout_ms, abs=1.5)
        assert int(r["outside_ms"]) == pytest.approx(per_rollout_ms - float(r["rollout_ms"]), abs=1.5)


def test_bad_counts_are_refused():
    with pytest.raises(ValueError, match="rollouts and passes"):
        bench_executors(rollouts=0)
