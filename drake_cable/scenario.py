"""Scenario files: which robot, which trajectory, controller settings, mode.

A scenario is YAML loaded with ``pydrake.common.yaml.yaml_load_typed`` into the dataclasses
below; :func:`load_scenario` adds value checks and reports any problem as one
:class:`~drake_cable.errors.ScenarioError` naming the file and the field. Unknown fields are
errors (a typo never passes silently).

Shipped scenarios live in ``diagrams/``; ``load_scenario("bmarm_star")`` finds them by name.
"""

import copy
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_cable.control.reactive import ControllerSettings, theta_vector
from drake_cable.errors import ScenarioError
from drake_cable.hardware.config import HardwareConfig, hardware_problems
from drake_cable.learning.ilc import ILCSettings

MODES = ("simulation", "hardware")
SHAPES = ("star", "rose", "cylinder_sine", "spherical_helix", "toroidal", "rectangular", "waypoints", "hold")
INTEGRATION_SCHEMES = (
    "runge_kutta2",
    "runge_kutta3",
    "runge_kutta5",
    "semi_explicit_euler",
    "explicit_euler",
    "implicit_euler",
)


@dataclass
class OrientationConfig:
    """Orientation path of a pose trajectory: R_d = Rot_W(axis, amplitude·sin(2π·cycles·σ))·R0,
    R0 the start orientation (see :class:`drake_cable.trajectories.OrientationPath`)."""

    axis: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    amplitude: float = 0.0
    cycles: float = 1.0


@dataclass
class TrajectoryConfig:
    """The reference trajectory; it always starts at the robot's x0 = s2(q_initial).

    ``shape`` selects the path (formulas in docs/trajectories.md); unset parameters take the
    shape's defaults. ``vertices`` (star) and ``points`` (waypoints) are offsets from x0: 2-D
    plane coordinates for the star, 3-D world offsets for way points.
    """

    shape: str = "star"
    duration: float = 5.0
    plane: str | None = None
    amplitude: float | None = None
    petals: int | None = None
    radius: float | None = None
    height: float | None = None
    waves: int | None = None
    turns: float | None = None
    major_radius: float | None = None
    minor_radius: float | None = None
    windings: int | None = None
    width: float | None = None
    scale: float = 1.0
    vertices: list[list[float]] | None = None
    points: list[list[float]] | None = None
    segment_durations: list[float] | None = None
    orientation: OrientationConfig = field(default_factory=OrientationConfig)


@dataclass
class ThetaConfig:
    """θ = [d_1..d_n, ln α, ln β] given as d (default zeros), α > 0 and β ≥ 0."""

    d: list[float] | None = None
    alpha: float = 1e-6
    beta: float = 0.0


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


@dataclass
class SimulationConfig:
    """Simulated plant and run limits.

    Attributes:
        plant_time_step: 0 for a continuous plant integrated by ``integration_scheme`` with a
            fixed ``max_step_size``; > 0 for a discrete plant with that step. Both ≤ 1 ms
            (5 ms steps diverge with SpiderArm's light wrist links).
        force_mode: how the cable system applies tensions (``generalized``, the default, or
            ``spatial``; see :class:`~drake_cable.systems.cable_actuation.CableActuation`).

        max_tracking_error: the run fails when ‖e‖ (position part) exceeds this [m].
    """

    plant_time_step: float = 0.0
    integration_scheme: str = "runge_kutta2"
    max_step_size: float = 1e-3
    force_mode: str = "generalized"
    max_tracking_error: float = 0.5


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

    # ------------------------------------------------------------------ derived values

    def theta0(self, n: int) -> np.ndarray:
        """θ₀ = [d, ln α, ln β] (β = 0 → −∞)."""
        d = np.zeros(n) if self.theta.d is None else np.asarray(self.theta.d, dtype=float)
        if d.shape != (n,) or not np.all(np.isfinite(d)):
            raise ScenarioError(
                f"{self.source or self.name}: theta.d: expected {n} finite values (one per joint), got {self.theta.d}"
            )
        return theta_vector(d, self.theta.alpha, self.theta.beta)

    def run_duration(self) -> float:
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


_SCENARIO_DIR = Path(__file__).resolve().parents[1] / "diagrams"


def scenario_directory() -> Path:
    """The folder holding the shipped scenario files."""
    if _SCENARIO_DIR.is_dir():
        return _SCENARIO_DIR
    try:  # installed (non-editable): shipped as the drake_cable_scenarios package
        import drake_cable_scenarios

        return Path(drake_cable_scenarios.__file__).parent
    except ImportError:  # pragma: no cover
        return _SCENARIO_DIR


def shipped_scenarios() -> list[str]:
    """Names of the shipped scenario files (study files, which list ``cases``, excluded)."""
    import yaml

    names = []
    for p in sorted(scenario_directory().glob("*.yaml")):
        data = yaml.safe_load(p.read_text())
        if isinstance(data, dict) and "cases" not in data:
            names.append(p.stem)
    return names


def resolve_scenario_path(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.exists():
        return path
    candidate = scenario_directory() / f"{name_or_path}.yaml"
    if path.suffix == "" and candidate.is_file():
        return candidate
    shipped = shipped_scenarios()
    raise ScenarioError(f"{name_or_path}: no such scenario file (shipped scenarios: {', '.join(shipped)})")


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load and check a scenario file (or a shipped scenario by name)."""
    from pydrake.common.yaml import yaml_load_typed

    path = resolve_scenario_path(name_or_path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario file ({exc.strerror})") from None
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as exc:  # yaml_load_typed raises RuntimeError/ValueError/TypeError
        raise ScenarioError(f"{path}: {exc}") from None
    scenario.source = str(path)
    if not scenario.name:
        scenario.name = path.stem
    check_scenario(scenario)
    return scenario


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Load a scenario from YAML text."""
    from pydrake.common.yaml import yaml_load_typed

    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except Exception as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    scenario.source = source if Path(source).exists() else ""
    scenario.name = scenario.name or Path(source).stem
    check_scenario(scenario, source)
    return scenario


def apply_overrides(s: Scenario, overrides: list[str]) -> Scenario:
    """A copy of ``s`` with ``KEY=VALUE`` settings applied, KEY a dotted path into the scenario
    file's fields and VALUE in YAML (``controller.avoidance_form=caspr``, ``theta.beta=0.01``,
    ``controller.kp=[100]``). The result is checked like a loaded file; a bad key or value raises
    a :class:`ScenarioError` that names the override."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    for item in overrides:
        key, sep, value = item.partition("=")
        parts = key.strip().split(".")
        if not sep or not all(parts):
            raise ScenarioError(f"override {item!r}: expected KEY=VALUE, e.g. theta.beta=0.01")
        try:
            nested = yaml.safe_load(value) if value.strip() else None
        except yaml.YAMLError as exc:
            raise ScenarioError(f"override {item!r}: the value is not YAML ({exc})") from None
        for part in reversed(parts):
            nested = {part: nested}
        try:
            s = yaml_load_typed(schema=Scenario, data=yaml.safe_dump(nested), defaults=s)
        except Exception as exc:  # yaml_load_typed raises RuntimeError/ValueError/TypeError
            raise ScenarioError(f"override {item!r}: {exc}") from None
    check_scenario(s, s.source or s.name)
    return s


def check_scenario(s: Scenario, source: str | None = None) -> None:
    """Value checks that the typed loader cannot do. Raises ScenarioError naming the field."""
    where = source or s.source or s.name or "<scenario>"

    def fail(field_name: str, reason: str):
        raise ScenarioError(f"{where}: {field_name}: {reason}")

    if s.mode not in MODES:
        fail("mode", f"unknown mode {s.mode!r} (known: {', '.join(MODES)})")
    t = s.trajectory
    if t.shape not in SHAPES:
        fail("trajectory.shape", f"unknown shape {t.shape!r} (known: {', '.join(SHAPES)})")
    if not (t.duration > 0 and math.isfinite(t.duration)):
        fail("trajectory.duration", f"must be positive, got {t.duration}")
    if s.duration is not None and not (s.duration > 0 and math.isfinite(s.duration)):
        fail("duration", f"must be positive, got {s.duration}")
    c = s.controller
    if not (c.rate_hz > 0 and math.isfinite(c.rate_hz)):
        fail("controller.rate_hz", f"must be positive, got {c.rate_hz}")
    if not s.theta.alpha > 0:
        fail("theta.alpha", f"must be positive (θ holds ln α), got {s.theta.alpha}")
    if not s.theta.beta >= 0:
        fail("theta.beta", f"must be >= 0, got {s.theta.beta}")
    sim = s.simulation
    if sim.integration_scheme not in INTEGRATION_SCHEMES:
        fail("simulation.integration_scheme", f"unknown scheme {sim.integration_scheme!r}")
    if not 0 < sim.max_step_size <= 1e-3:
        fail(
            "simulation.max_step_size",
            f"must be in (0, 1e-3] s (5 ms steps diverge), got {sim.max_step_size}",
        )
    if not 0 <= sim.plant_time_step <= 1e-3:
        fail("simulation.plant_time_step", f"must be 0 (continuous) or <= 1e-3 s, got {sim.plant_time_step}")
    from drake_cable.systems.cable_actuation import FORCE_MODES

    if sim.force_mode not in FORCE_MODES:
        fail("simulation.force_mode", f"must be {' or '.join(FORCE_MODES)}, got {sim.force_mode!r}")
    if not sim.max_tracking_error > 0:
        fail("simulation.max_tracking_error", "must be positive")
    from drake_cable.control.avoidance import AVOIDANCE_FORMS
    from drake_cable.control.solvers import SOLVERS
    from drake_cable.learning.executors import EXECUTORS
    from drake_cable.learning.performance import NORMALIZATIONS

    fb = s.feedback
    if fb.mode not in ("true_state", "measured"):
        fail("feedback.mode", f"must be true_state or measured, got {fb.mode!r}")
    if not fb.length_noise >= 0 or not fb.encoder_noise >= 0 or not fb.encoder_resolution >= 0:
        fail("feedback", "noise levels and the encoder resolution must be >= 0")
    if fb.seed < 0:
        fail("feedback.seed", "must be >= 0")
    ilc = s.ilc
    if ilc.optimizer not in ("pattern_search", "particle_swarm"):
        fail("ilc.optimizer", f"unknown optimizer {ilc.optimizer!r} (pattern_search, particle_swarm)")
    if ilc.performance.normalization not in NORMALIZATIONS:
        fail("ilc.performance.normalization", f"unknown mode (known: {', '.join(NORMALIZATIONS)})")
    if ilc.executor not in EXECUTORS:
        fail("ilc.executor", f"unknown executor {ilc.executor!r} (known: {', '.join(EXECUTORS)})")
    if ilc.workers < 1:
        fail("ilc.workers", "must be >= 1")

    if c.solver not in SOLVERS:
        fail("controller.solver", f"unknown solver {c.solver!r} (known: {', '.join(SOLVERS)})")
    if c.avoidance_form not in AVOIDANCE_FORMS:
        fail(
            "controller.avoidance_form",
            f"unknown form {c.avoidance_form!r} (known: {', '.join(AVOIDANCE_FORMS)})",
        )

    # hardware mode (the section is checked in every mode, so a typo never waits for a lab day;
    # the event timing against the control period only in mode hardware)
    hardware_period = 1.0 / c.rate_hz if s.mode == "hardware" else None
    for name, reason in hardware_problems(s.hardware, hardware_period):
        fail(f"hardware.{name}", reason)
    if s.mode == "hardware" and s.hardware.transport == "serial" and not s.hardware.serial_port:
        fail("hardware.serial_port", "must name the serial device for transport serial (e.g. /dev/ttyUSB0)")


def scenario_to_dict(s: Scenario) -> dict:
    """Plain-data form of a scenario (for summaries)."""
    return dataclasses.asdict(s)
