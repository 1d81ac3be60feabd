"""A scenario: which robot, which trajectory, controller settings, θ, mode and the sections of
simulation, feedback, learning and hardware, with one check of every value
(:meth:`Scenario.problems`).

The sections are the settings dataclasses of :mod:`drake_cable.config`; loading a file, ``--set``
overrides and the YAML round trip are in :mod:`drake_cable.scenario`.
"""

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_cable.config.checks import Problems, finite, finite_list, one_of, positive
from drake_cable.config.controller import ControllerSettings
from drake_cable.config.hardware import HardwareConfig
from drake_cable.config.learning import ILCSettings
from drake_cable.config.simulation import FeedbackConfig, SimulationConfig
from drake_cable.config.trajectory import MAX_DURATION, TrajectoryConfig
from drake_cable.errors import ScenarioError
from drake_cable.files.text import describe

__all__ = ["MAX_TICKS", "MODES", "Scenario", "ThetaConfig", "theta_vector"]

MODES = ("simulation", "hardware")
#: Largest number of control ticks of one run (e.g. 14 h at 200 Hz).
MAX_TICKS = 10_000_000
#: Largest |q| of an initial configuration [rad or m] (the model format's bound).
COORDINATE_MAX = 1e3
#: Longest scenario name (it labels outputs) [characters].
NAME_MAX = 200


def theta_vector(d, alpha: float, beta: float) -> np.ndarray:
    """θ = [d_1..d_n, ln α, ln β] (β = 0 gives ln β = −∞)."""
    with np.errstate(divide="ignore"):
        return np.concatenate([np.asarray(d, dtype=float), [math.log(alpha)], [np.log(beta)]])


@dataclass
class ThetaConfig:
    """θ = [d_1..d_n, ln α, ln β] given as d (default zeros), α > 0 and β ≥ 0 (all finite)."""

    d: list[float] | None = None
    alpha: float = 1e-6
    beta: float = 0.0

    def problems(self) -> Problems:
        out: Problems = []
        if self.d is not None:
            reason = finite_list(self.d, None, -1e3, 1e3)
            if reason:
                out.append(("d", reason))
        reason = positive(self.alpha, 1e12)
        if reason:
            out.append(("alpha", f"{reason} (θ holds ln α)"))
        reason = finite(self.beta, 0.0, 1e12)
        if reason:
            out.append(("beta", reason))
        return out


@dataclass
class Scenario:
    """One run: robot, trajectory, controller, θ, initial state and simulation settings.

    Attributes:
        name: label (defaults to the file name).
        robot: a bundled robot name or a model file path (relative to the scenario file).
        mode: ``simulation`` or ``hardware`` (a real or emulated arm over LCM or serial, see
            ``hardware`` and docs/hardware_mode.md).
        q_initial: initial joint positions (model order); default the model's q_initial.
        duration: run length [s]; default the trajectory's duration.
        source: the file it was loaded from ("" for one built in Python).
    """

    name: str = ""
    robot: str = "bmarm"
    mode: str = "simulation"
    q_initial: list[float] | None = None
    duration: float | None = None
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    controller: ControllerSettings = field(default_factory=ControllerSettings)
    theta: ThetaConfig = field(default_factory=ThetaConfig)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    feedback: FeedbackConfig = field(default_factory=FeedbackConfig)
    ilc: ILCSettings = field(default_factory=ILCSettings)
    hardware: HardwareConfig = field(default_factory=HardwareConfig)
    source: str = ""

    # ------------------------------------------------------------------ checks

    def problems(self) -> Problems:
        """Every wrong value as ``(field, reason)`` pairs, field a dotted path (``controller.kp``).
        Sizes that depend on the robot (θ's d, q_initial, gains per coordinate) are checked when
        the robot is known."""
        out: Problems = []
        if not isinstance(self.name, str) or len(self.name) > NAME_MAX or not self.name.isprintable():
            out.append(
                (
                    "name",
                    f"must be at most {NAME_MAX} printable characters (no line breaks), got {describe(self.name)}",
                )
            )
        reason = one_of(self.mode, MODES, "mode")
        if reason:
            out.append(("mode", reason))
        if not isinstance(self.robot, str) or not self.robot:
            out.append(("robot", f"must name a bundled robot or a model file, got {describe(self.robot)}"))
        if self.duration is not None:
            reason = positive(self.duration, MAX_DURATION)
            if reason:
                out.append(("duration", reason))
        if self.q_initial is not None:
            reason = finite_list(self.q_initial, None, -COORDINATE_MAX, COORDINATE_MAX)
            if reason:
                out.append(("q_initial", reason))
        for section in ("trajectory", "controller", "theta", "simulation", "feedback", "ilc"):
            out += [(f"{section}.{f}", r) for f, r in getattr(self, section).problems()]
        # the hardware section is checked in every mode, so a typo never waits for a lab day; the
        # event timing against the control period only in mode hardware
        period = (
            self.controller.period if self.mode == "hardware" and not self.controller.problems() else None
        )
        out += [(f"hardware.{f}", r) for f, r in self.hardware.problems(period)]
        if self.mode == "hardware" and self.hardware.transport == "serial" and not self.hardware.serial_port:
            out.append(
                (
                    "hardware.serial_port",
                    "must name the serial device for transport serial (e.g. /dev/ttyUSB0)",
                )
            )
        if not out:
            duration = self.run_duration()
            ticks = duration * self.controller.rate_hz
            if ticks > MAX_TICKS:
                where = "duration" if self.duration is not None else "trajectory.duration"
                out.append(
                    (
                        where,
                        f"{duration:g} s at {self.controller.rate_hz:g} Hz is {ticks:.3g} ticks, more than {MAX_TICKS:.0e}",
                    )
                )
        return out

    def check(self, where: str | None = None) -> "Scenario":
        """Raise :class:`ScenarioError` ``WHERE: FIELD: reason`` for the first wrong value."""
        problems = self.problems()
        if problems:
            name, reason = problems[0]
            raise ScenarioError(f"{where or self.source or self.name or '<scenario>'}: {name}: {reason}")
        return self

    # ------------------------------------------------------------------ derived values

    def theta0(self, n: int) -> np.ndarray:
        """θ₀ = [d, ln α, ln β] (β = 0 → −∞) for a robot of n joints."""
        d = np.zeros(n) if self.theta.d is None else np.asarray(self.theta.d, dtype=float)
        if d.shape != (n,) or not np.all(np.isfinite(d)):
            raise ScenarioError(
                f"{self.source or self.name}: theta.d: expected {n} finite values (one per joint), got {describe(self.theta.d)}"
            )
        return theta_vector(d, self.theta.alpha, self.theta.beta)

    def run_duration(self) -> float:
        """The run's length [s]: ``duration``, else the trajectory's."""
        return self.trajectory.duration if self.duration is None else self.duration

    def robot_path(self) -> str:
        """The robot argument for ``load_robot``: names stay names, relative paths are taken
        relative to the scenario file."""
        p = Path(self.robot)
        if p.suffix in (".yaml", ".yml") and not p.is_absolute() and self.source:
            candidate = Path(self.source).parent / p
            if candidate.exists():
                return str(candidate)
        return self.robot

    def replace(self, **changes) -> "Scenario":
        """A deep copy with top-level fields replaced."""
        new = copy.deepcopy(self)
        for key, value in changes.items():
            if not hasattr(new, key):
                raise ScenarioError(f"Scenario has no field {key!r}")
            setattr(new, key, value)
        return new
