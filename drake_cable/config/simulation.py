"""Settings of the simulated plant (a scenario's ``simulation`` section) and of the feedback the
controller gets (``feedback``), with their checks.

The integrator is Drake's own :class:`pydrake.systems.analysis.SimulatorConfig` (``simulation.
simulator``); a continuous plant uses it with fixed steps (5 ms steps diverge with SpiderArm's
light wrist links, so ``max_step_size`` ≤ 1 ms; error control is off).
"""

from dataclasses import dataclass, field

from pydrake.systems.analysis import SimulatorConfig

from drake_cable.config.checks import Problems, finite, integer, one_of, positive
from drake_cable.files.text import describe

__all__ = ["FEEDBACK_MODES", "FORCE_MODES", "INTEGRATION_SCHEMES", "FeedbackConfig", "SimulationConfig"]

#: How the cable system applies tensions (see :class:`~drake_cable.systems.cable_actuation.CableActuation`).
FORCE_MODES = ("generalized", "spatial")
#: Drake's fixed-step schemes the project allows.
INTEGRATION_SCHEMES = (
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "semi_explicit_euler",
    "explicit_euler",
    "implicit_euler",
)
FEEDBACK_MODES = ("true_state", "measured")
_MAX_STEP = 1e-3


def default_simulator() -> SimulatorConfig:
    """RK2 with fixed 1 ms steps (the scenarios' integration; RK3 at 0.25 ms is the reference)."""
    return SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=1e-3, use_error_control=False)


@dataclass
class SimulationConfig:
    """Simulated plant and run limits.

    Attributes:
        plant_time_step: 0 for a continuous plant integrated by ``simulator`` (fixed steps of
            ``simulator.max_step_size``); > 0 for a discrete plant with that step. Both ≤ 1 ms.
        simulator: Drake's integrator settings (``integration_scheme``, ``max_step_size``; the
            others are Drake's and keep their meaning: ``accuracy`` in (0, 1] (unused with fixed
            steps), ``start_time`` 0, ``target_realtime_rate`` 0 (as fast as possible) or in
            [0.1, 100]).
        force_mode: how the cable system applies tensions (``generalized``, the default, or
            ``spatial``; see :class:`~drake_cable.systems.cable_actuation.CableActuation`).
        max_tracking_error: the run fails when ‖e‖ (position part) exceeds this [m].
    """

    plant_time_step: float = 0.0
    simulator: SimulatorConfig = field(default_factory=default_simulator)
    force_mode: str = "generalized"
    max_tracking_error: float = 0.5

    def problems(self) -> Problems:
        out: Problems = []
        reason = finite(self.plant_time_step, 0.0, _MAX_STEP)
        if reason:
            out.append(("plant_time_step", f"{reason} (0: continuous; 5 ms steps diverge)"))
        sim = self.simulator
        reason = one_of(sim.integration_scheme, INTEGRATION_SCHEMES, "scheme")
        if reason:
            out.append(("simulator.integration_scheme", reason))
        reason = positive(sim.max_step_size, _MAX_STEP)
        if reason:
            out.append(("simulator.max_step_size", f"{reason} (5 ms steps diverge)"))
        if sim.use_error_control:
            out.append(("simulator.use_error_control", "must be false (fixed steps; see docs/choices.md)"))
        reason = positive(sim.accuracy, 1.0)
        if reason:
            out.append(("simulator.accuracy", reason))
        if sim.start_time != 0.0:
            out.append(
                ("simulator.start_time", f"must be 0 (a run starts at t = 0), got {describe(sim.start_time)}")
            )
        rate = sim.target_realtime_rate
        if rate != 0.0:
            reason = finite(rate, 0.1, 100.0)
            if reason:
                out.append(("simulator.target_realtime_rate", f"{reason} (0: as fast as possible)"))
        reason = one_of(self.force_mode, FORCE_MODES, "force mode")
        if reason:
            out.append(("force_mode", reason))
        reason = positive(self.max_tracking_error, 1e3)
        if reason:
            out.append(("max_tracking_error", reason))
        return out


@dataclass
class FeedbackConfig:
    """What the controller is fed (TCST 2023 §IV.C, simulation mode).

    Attributes:
        mode: ``true_state`` (the plant's q, q̇) or ``measured``: cable lengths with white
            Gaussian noise → forward kinematics (plus joint encoders for the directly actuated
            joints, which cable lengths cannot observe) → (q, q̇).
        length_noise: σ of the length noise [m]; the paper gives none, our default 0.1 mm.
        encoder_noise, encoder_resolution: joint encoders' noise σ and quantisation.
        seed: noise seed (the noise of sample k is a function of (seed, k): reproducible).
        velocity_filter_tau: time constant of the filtered-difference velocity estimate [s].
        fk_max_iterations: bound on the Gauss-Newton iterations per sample.
    """

    mode: str = "true_state"
    length_noise: float = 1e-4
    encoder_noise: float = 0.0
    encoder_resolution: float = 0.0
    seed: int = 0
    velocity_filter_tau: float = 0.0
    fk_max_iterations: int = 20

    def problems(self) -> Problems:
        out: Problems = []
        reason = one_of(self.mode, FEEDBACK_MODES, "mode")
        if reason:
            out.append(("mode", reason))
        for name in ("length_noise", "encoder_noise", "encoder_resolution"):
            reason = finite(getattr(self, name), 0.0, 1.0)
            if reason:
                out.append((name, reason))
        reason = finite(self.velocity_filter_tau, 0.0, 10.0)
        if reason:
            out.append(("velocity_filter_tau", reason))
        reason = integer(self.seed, 0, 2**32 - 1)
        if reason:
            out.append(("seed", reason))
        reason = integer(self.fk_max_iterations, 1, 10_000)
        if reason:
            out.append(("fk_max_iterations", reason))
        return out
