"""``bench hardware``: the hardware loop in real time against the emulated arm in a child
process (serial pty)."""

from __future__ import annotations

from drake_cable.runner import run_with_emulator
from drake_cable.scenario import load_scenario


def bench_hardware(repeats: int = 1, duration: float | None = None, helix_10s: bool = False) -> list[dict]:
    """The hardware loop in real time against the emulated arm in a child process (serial pty):
    per run, the controller's tick, the command latency and the period jitter (p50 / p99 [ms]),
    deadline misses, the loop process's CPU share, the emulator's achieved status rate and the
    outcome. ``helix_10s``: the 10 s helix of ``bmarm_helix_ilc``'s pace (else the shipped 20 s
    one); ``duration`` shortens the run."""

    rows = []
    for i in range(repeats):
        scenario = load_scenario("bmarm_helix_hardware")
        if helix_10s:
            scenario.trajectory.duration = 10.0
        if duration is not None:
            scenario.duration = duration
        result, stats = run_with_emulator(scenario, None)
        s = result.summary
        lt = s["loop_timing_ms"]

        def pair(key, lt=lt):
            p50, p99 = lt[f"{key}_p50"], lt[f"{key}_p99"]
            return (float("nan") if p50 is None else p50, float("nan") if p99 is None else p99)

        rows.append(
            {
                "robot": f"bmarm helix {scenario.trajectory.duration:g} s, run {i + 1} ({scenario.run_duration():g} s)",
                "tick": pair("tick"),
                "latency": pair("latency"),
                "period_jitter": pair("period_jitter"),
                "deadline_misses": f"{lt['deadline_misses']} / {lt['commands_sent']}",
                "loop_cpu": "n/a" if lt["cpu_share"] is None else f"{lt['cpu_share'] * 100:.0f} %",
                "status_rate_hz": f"{stats.status_rate_hz:.0f}",
                "outcome": "success" if s["success"] else f"FAILED at {s['failure_time']:.2f} s",
                "max_error_mm": f"{s['max_tracking_error'] * 1e3:.1f}"
                if s.get("max_tracking_error")
                else "n/a",
                "priority": s.get("loop_priority", "n/a"),
            }
        )
    return rows
