"""``bench growth``: rows of tick, QP and tick − QP per generated robot and run, the fits of d
against n and m, the scenario a run uses, and the command's output."""

import numpy as np
import pytest
import yaml

from drake_cable.bench.growth import (
    QUICK_SWEEPS,
    bench_growth,
    fit_growth,
    format_growth,
    growth_scenario,
    summarize_growth,
)
from drake_cable.bench.growth_robots import write_growth_model
from drake_cable.cli import main
from drake_cable.scenario import parse_scenario


def test_the_fit_recovers_known_polynomials_and_slopes():
    n = np.array([3, 6, 12, 18, 24])
    fit = fit_growth(n, 0.2 + 0.03 * n + 0.004 * n**2, 2)
    np.testing.assert_allclose(fit["coefficients"], [0.2, 0.03, 0.004], rtol=1e-9)
    assert fit_growth(n, 5.0 * n**2, 2)["loglog_slope"] == pytest.approx(2.0)
    m = np.array([4, 8, 16, 32, 52, 76])
    linear = fit_growth(m, 0.1 + 0.002 * m, 1)
    np.testing.assert_allclose(linear["coefficients"], [0.1, 0.002], rtol=1e-9)
    assert 0.0 < linear["loglog_slope"] < 1.0  # a fixed cost lowers the slope
    assert fit_growth(m, 3.0 * m**1.5, 1)["loglog_slope"] == pytest.approx(1.5)
    bent = fit_growth(m, np.where(m < 52, m, m**2 / 52.0), 1)
    assert bent["end_slope"] == pytest.approx(2.0) and bent["loglog_slope"] < 2.0
    with pytest.raises(ValueError, match="two positive"):
        fit_growth([3], [1.0], 1)


def test_the_verdict_follows_the_slopes():
    rows = [
        {
            "sweep": "m",
            "n": 3,
            "m": m,
            "tick_p50_ms": 1.0 + m**2,
            "qp_p50_ms": 1.0,
            "d_ms": float(m**2),
            "success": True,
        }
        for m in (4, 8, 16)
    ]
    summary = summarize_growth(rows)
    assert set(summary) == {"m"}
    assert summary["m"]["fit"]["loglog_slope"] == pytest.approx(2.0)
    assert summary["m"]["within_goal"] is False
    assert "NOT within" in format_growth(summary, "title")


def test_the_scenario_runs_the_generic_controller_with_or_without_avoidance(tmp_path):
    path = write_growth_model(6, 8, tmp_path)
    plain = parse_scenario(growth_scenario(path, 1.0), str(tmp_path / "s.yaml"))
    assert plain.controller.manipulability.enabled and plain.controller.null_space.weight > 0.0
    assert not plain.controller.interference.enabled and not plain.controller.joint_limits.enabled
    data = yaml.safe_load(growth_scenario(path, 1.0, avoidance=True))
    assert len(data["controller"]["interference"]["body_pairs"]) == 10  # 6 links: 15 pairs, 5 neighbours
    avoid = parse_scenario(yaml.safe_dump(data), str(tmp_path / "s.yaml"))
    assert avoid.controller.interference.enabled and avoid.controller.joint_limits.enabled


def test_a_short_bench_gives_rows_and_fits(tmp_path):
    rows = bench_growth(repeats=2, duration=0.1, sweeps=QUICK_SWEEPS, folder=tmp_path)
    sizes = [(s, n, m) for s, n, m in [(r["sweep"], r["n"], r["m"]) for r in rows]]
    assert sizes == [("n", 3, 8)] * 2 + [("n", 6, 8)] * 2 + [("m", 3, 4)] * 2 + [("m", 3, 8)] * 2
    for r in rows:
        assert 0.0 < r["qp_p50_ms"] < r["tick_p50_ms"]
        assert r["d_ms"] == pytest.approx(r["tick_p50_ms"] - r["qp_p50_ms"])
        assert r["success"]
    summary = summarize_growth(rows)
    for sweep in ("n", "m"):
        fit = summary[sweep]["fit"]
        assert len(fit["coefficients"]) == 2 and np.isfinite(fit["loglog_slope"])
        assert isinstance(summary[sweep]["within_goal"], bool)
        assert [t["runs"] for t in summary[sweep]["table"]] == [2, 2]


def test_the_command_prints_the_tables_and_fits(capsys):
    assert main(["bench", "growth", "--quick", "--repeats", "1", "--duration", "0.1", "--avoidance"]) == 0
    out = capsys.readouterr().out
    assert "loop-speed figure" in out and "link-link interference" in out
    assert "n=6 m=8" in out and "n=3 m=4" in out
    assert "d against n:" in out and "d against m:" in out
