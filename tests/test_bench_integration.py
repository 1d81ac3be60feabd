"""``bench integration``: a scheme's closed-loop error against RK3 at 0.25 ms, per horizon; the
reference against itself is exact; the command's table."""

import pytest

from drake_cable.bench.integration import REFERENCE, integration_errors
from drake_cable.cli import main
from drake_cable.errors import DrakeCableError


@pytest.fixture(scope="module")
def rows():
    schemes = (REFERENCE, ("runge_kutta2", 1e-3), ("explicit_euler", 1e-3))
    return integration_errors("bmarm_star_twisted_avoid", schemes, horizons=(0.3, 5.0), duration=0.6)


def _row(rows, scheme, horizon):
    (row,) = [r for r in rows if r["scheme"] == scheme and r["horizon [s]"] == horizon]
    return row


def test_the_reference_against_itself_is_exact_and_horizons_end_at_the_run(rows):
    # 0.6 s at 100 Hz: the last tick is at 0.59 s; the 5 s horizon is beyond the run, dropped
    assert sorted({r["horizon [s]"] for r in rows}) == ["0.3", "0.59"]
    same = _row(rows, "runge_kutta3 0.25 ms", "0.59")
    assert float(same["max|dx| [m]"]) == 0.0 and float(same["max|dq|"]) == 0.0  # deterministic
    assert same["failure"] == "-"


def test_a_coarser_scheme_is_off_by_more_and_the_error_grows_with_the_horizon(rows):
    rk2 = float(_row(rows, "runge_kutta2 1 ms", "0.59")["max|dx| [m]"])
    euler = float(_row(rows, "explicit_euler 1 ms", "0.59")["max|dx| [m]"])
    assert 0.0 < rk2 < 1e-4  # second order at 1 ms: micrometres
    assert euler > 10 * rk2  # first order
    assert float(_row(rows, "runge_kutta2 1 ms", "0.3")["max|dx| [m]"]) <= rk2
    assert float(_row(rows, "runge_kutta2 1 ms", "0.59")["wall ÷ reference"]) > 0.0


def test_an_unknown_scenario_is_named():
    with pytest.raises(DrakeCableError, match="no_such_scenario.*no such scenario"):
        integration_errors("no_such_scenario", duration=0.1)


def test_the_command_prints_the_table(capsys):
    args = ["bench", "integration", "--scenario", "bmarm_star", "--duration", "0.3", "--quick"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "against RK3 at 0.25 ms" in out and "loop-speed figure" in out
    assert "bmarm_star | runge_kutta2 1 ms | 0.29 |" in out
