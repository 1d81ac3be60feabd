"""The robustness study of TCST 2023 Table IV: nine robot-trajectory cases run with noisy
cable-length feedback, once with θ₀ and once after ILC, side by side with the paper's values.

A study file (``diagrams/table4.yaml``) lists the cases: a base scenario, the trajectory, the
initial pose and θ₀, and the paper's numbers. :func:`run_study` runs each case's ILC through
:func:`~drake_cable.learning.ilc.run_ilc` (so any ILC executor, checkpointing and resume apply),
then writes ``DIR/table4.csv`` and ``DIR/table4.md``. A case whose run fails is reported as
"Fail (t = …)", never as a crash.

The study folder is one output set (:mod:`drake_cable.output_set`): each case's ILC writes its
own set ``DIR/<case>/``, and after each case the tables (the cases finished so far) and the case
folders (carried over as hard links) are swapped in as a new study set, so the tables always
describe the case folders beside them. A folder that cannot be written stops the study (it is
not a case's failure).
"""

import copy
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from drake_cable.config.checks import Problems, finite, finite_list, integer, one_of, positive
from drake_cable.config.learning import NORMALIZATIONS
from drake_cable.config.simulation import FeedbackConfig
from drake_cable.config.trajectory import MAX_DURATION, TrajectoryConfig
from drake_cable.errors import DrakeCableError, OutputError, ScenarioError
from drake_cable.files.safe_yaml import read_yaml
from drake_cable.files.typed import load_typed
from drake_cable.learning.ilc import executor_settings, run_ilc
from drake_cable.learning.report import is_ilc_file
from drake_cable.output_set import OutputSet, prepare_folder, read_manifest, step
from drake_cable.scenario import apply_overrides, load_scenario, resolve_scenario_path


@dataclass
class PaperValues:
    """One row of the paper's Table IV (None where the paper reports "Fail" or "–")."""

    rmse_before: list[float] | None = None
    fail_before_time: float | None = None
    rmse_after: list[float] | None = None
    force_before: float | None = None
    force_after: float | None = None
    direct_before: float | None = None
    direct_after: float | None = None
    controller_s: float | None = None
    net_s: float | None = None


@dataclass
class StudyCase:
    """One case: ``scenario`` (shipped name or path) with these overrides."""

    name: str = ""
    robot_label: str = ""
    trajectory_label: str = ""
    scenario: str = ""
    q_initial: list[float] | None = None
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    beta: float | None = None
    max_tracking_error: float | None = None
    paper: PaperValues = field(default_factory=PaperValues)


@dataclass
class StudySettings:
    """The study: its cases, the feedback noise, the ILC budget and the quick mode.

    Attributes:
        feedback: the noisy feedback of every case (TCST 2023: "white Gaussian noise", level
            unstated; ours σ = 0.1 mm on the cable lengths).
        ilc_iterations: pattern-search iterations per case (the paper does not say).
        normalization: P's normalisation (``running_min`` copes with a failing θ₀).
        quick_duration, quick_iterations: the ``--quick`` shortening.
    """

    name: str = "table4"
    feedback: FeedbackConfig = field(default_factory=lambda: FeedbackConfig(mode="measured"))
    ilc_iterations: int = 5
    normalization: str = "running_min"
    quick_duration: float = 0.5
    quick_iterations: int = 1
    cases: list[StudyCase] = field(default_factory=list)

    def problems(self) -> Problems:
        """Every wrong value as ``(field, reason)`` pairs (the cases' scenarios are checked
        when they are built, :func:`case_scenario`)."""
        out: Problems = []
        for name, reason in (
            ("ilc_iterations", integer(self.ilc_iterations, 1, 10_000)),
            ("quick_iterations", integer(self.quick_iterations, 1, 10_000)),
            ("quick_duration", positive(self.quick_duration, MAX_DURATION)),
            ("normalization", one_of(self.normalization, NORMALIZATIONS, "normalization")),
        ):
            if reason:
                out.append((name, reason))
        out += [(f"feedback.{f}", r) for f, r in self.feedback.problems()]
        if not self.cases:
            out.append(("cases", "the study lists no case"))
        names = [c.name for c in self.cases]
        if len(set(names)) != len(names) or not all(names):
            out.append(("cases", "every case needs a unique name"))
        for i, case in enumerate(self.cases):
            where = f"cases[{i}]"
            if not case.scenario:
                out.append((f"{where}.scenario", "must name a shipped scenario or a scenario file"))
            out += [(f"{where}.trajectory.{f}", r) for f, r in case.trajectory.problems()]
            if case.q_initial is not None and (reason := finite_list(case.q_initial, None, -1e3, 1e3)):
                out.append((f"{where}.q_initial", reason))
            if case.beta is not None and (reason := finite(case.beta, 0.0, 1e12)):
                out.append((f"{where}.beta", reason))
            if case.max_tracking_error is not None and (reason := positive(case.max_tracking_error, 1e3)):
                out.append((f"{where}.max_tracking_error", reason))
        return out


def load_study(path: str | Path) -> StudySettings:
    """Load a study file (or a shipped study by name); raises ScenarioError naming the file and
    the field. Every case's scenario is found and checked here, before anything runs."""
    path = resolve_scenario_path(path)
    data = read_yaml(path, what="study file", error=ScenarioError.at)
    if data is None:
        raise ScenarioError.at(str(path), "", "the file is empty (a study lists cases)")
    study = load_typed(data, StudySettings, str(path), error=ScenarioError.at)
    problems = study.problems()
    if problems:
        raise ScenarioError.at(str(path), *problems[0])
    for i, case in enumerate(study.cases):
        try:
            resolve_scenario_path(case.scenario)
        except ScenarioError as exc:
            raise ScenarioError.at(str(path), f"cases[{i}].scenario", str(exc)) from None
        try:
            case_scenario(study, case, quick=False)
        except ScenarioError as exc:
            raise ScenarioError.at(str(path), f"cases[{i}]", str(exc)) from None
    return study


def case_scenario(study: StudySettings, case: StudyCase, quick: bool, overrides: list[str] | None = None):
    """The scenario of one case (base scenario + the case's changes + noisy feedback + ILC
    budget), then ``overrides`` (``KEY=VALUE``, see :func:`drake_cable.scenario.apply_overrides`)."""
    s = load_scenario(case.scenario)
    s.name = case.name
    s.trajectory = copy.deepcopy(case.trajectory)
    s.duration = None
    if case.q_initial is not None:
        s.q_initial = list(case.q_initial)
    if case.beta is not None:
        s.theta.beta = case.beta
    if case.max_tracking_error is not None:
        s.simulation.max_tracking_error = case.max_tracking_error
    s.feedback = copy.deepcopy(study.feedback)
    s.ilc.optimizer = "pattern_search"
    s.ilc.pattern_search.iterations = study.quick_iterations if quick else study.ilc_iterations
    s.ilc.performance.normalization = study.normalization
    if quick:
        s.duration = min(study.quick_duration, s.trajectory.duration)
    s.check(case.name)
    return apply_overrides(s, overrides) if overrides else s


def _run_columns(summary: dict | None, full: dict | None) -> dict:
    if not summary or not summary.get("success"):
        t = None if not full else full.get("failure_time")
        return {"status": "Fail" if t is None else f"Fail (t = {t:.2f} s)", "rmse": None}
    rmse = summary["rmse"]
    return {
        "status": "ok",
        "rmse": [rmse["x"], rmse["y"], rmse["z"]],
        "force": summary["mean_cable_force_norm"],
        "direct": summary["mean_direct_actuation_norm"],
    }


def run_study(
    study_path: str | Path,
    out_dir: str | Path,
    *,
    quick: bool = False,
    executor: str | None = None,
    workers: int | None = None,
    address: str | None = None,
    progress: bool = False,
    overrides: list[str] | None = None,
    animation: bool = True,
) -> list[dict]:
    """Run every case of the study (see the module docstring); returns the table rows.

    Each case runs in ``DIR/<case>/``; running the study again continues interrupted cases
    and reuses finished ones (nothing is recomputed; a case folder of other settings is an
    error). ``overrides`` apply to every case's scenario (e.g. ``controller.avoidance_form=caspr``).
    ``animation``: each case's rollout_best/ gets animation.html.
    """
    study = load_study(study_path)
    scenarios = [case_scenario(study, case, quick, overrides) for case in study.cases]
    executor_settings(scenarios[0], executor, workers)  # a bad count is the study's error, not a case's
    out = prepare_folder(out_dir, "study", is_study_entry)
    rows = []
    if not out.exists():
        _write_set(out, rows, study, quick, overrides)  # the (empty) study: case folders go in it
    for case, scenario in zip(study.cases, scenarios):
        case_dir = out / case.name
        t0 = time.perf_counter()
        try:
            result = run_ilc(
                scenario,
                case_dir,
                # a case's folder belongs to the study: an interrupted or finished case continues
                resume=(case_dir / "checkpoint.json").exists(),
                executor=executor,
                workers=workers,
                address=address,
                progress=progress,
                animation=animation,
            )
            report = result.report
            error = None
        except OutputError:
            raise
        except DrakeCableError as exc:
            report, error = None, str(exc)
        rows.append(_row(case, report, error, case_dir, time.perf_counter() - t0))
        _write_set(out, rows, study, quick, overrides)
    return rows


#: The files of a study folder (besides the case folders).
STUDY_FILES = ("table4.md", "table4.csv")


def is_study_entry(path: Path) -> bool:
    """A file or folder of a study folder: the tables, a case folder (an ILC folder)."""
    if path.is_dir():
        manifest = read_manifest(path)
        if manifest is not None:
            return manifest["kind"] == "ilc"
        return all(is_ilc_file(p) for p in path.iterdir())
    return path.is_file() and path.name in STUDY_FILES


def _write_set(out: Path, rows: list[dict], study: StudySettings, quick: bool, overrides) -> None:
    """The study set: the tables of ``rows`` and every case folder in ``out`` (hard links)."""
    cases = []
    if out.exists():  # the case folders, not temporary folders (".NAME.tmp-…") beside them
        cases = [
            p.name for p in out.iterdir() if not p.name.startswith(".") and p.is_dir() and is_study_entry(p)
        ]
    info = {"cases": [row["case"] for row in rows]}
    with OutputSet(out, "study", legacy=is_study_entry, carry=sorted(cases), info=info) as s:
        write_tables(s.path, rows, study, quick, overrides)


def _full_summary(case_dir: Path, which: str) -> dict | None:
    try:
        return json.loads((case_dir / f"rollout_{which}" / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def _row(case: StudyCase, report: dict | None, error: str | None, case_dir: Path, wall: float) -> dict:
    before_full = _full_summary(case_dir, "theta0")
    after_full = _full_summary(case_dir, "best")
    row = {
        "case": case.name,
        "robot": case.robot_label,
        "trajectory": case.trajectory_label,
        "before": _run_columns(report and report.get("summary_theta0"), before_full),
        "after": _run_columns(report and report.get("summary_best"), after_full),
        "controller_ms": None,
        "run_wall_s": None,
        "ilc_wall_s": report["wall_time_s"] if report else None,
        "ilc_rollouts": report["total_rollouts"] if report else None,
        "case_wall_s": wall,
        "error": error,
        "paper": case.paper.__dict__,
    }
    if before_full:
        row["controller_ms"] = (
            before_full["controller_time_ms"]["mean"] if before_full.get("controller_time_ms") else None
        )
        row["run_wall_s"] = before_full.get("wall_time_s")
    return row


def _fmt(x, digits=3) -> str:
    if x is None:
        return "–"
    if isinstance(x, float) and not math.isfinite(x):
        return "–"
    return f"{x:.{digits}g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"


def _rmse_cells(run: dict) -> list[str]:
    if run["rmse"] is None:
        return [run["status"]] * 3
    return [_fmt(v) for v in run["rmse"]]


def _paper_rmse(values, fail_time) -> list[str]:
    if values is None:
        return ["Fail" if fail_time is None else f"Fail (t = {fail_time:g} s)"] * 3
    return [_fmt(v) for v in values]


COLUMNS = [
    "robot", "trajectory",
    "rmse_x_before", "rmse_y_before", "rmse_z_before", "rmse_x_after", "rmse_y_after", "rmse_z_after",
    "force_before", "force_after", "direct_before", "direct_after",
    "controller_ms_per_tick", "run_wall_s", "ilc_wall_s", "ilc_rollouts",
]  # fmt: skip


def _cells(row: dict) -> list[str]:
    b, a = row["before"], row["after"]
    return [
        row["robot"],
        row["trajectory"],
        *_rmse_cells(b),
        *_rmse_cells(a),
        _fmt(b.get("force")) if b["rmse"] else b["status"],
        _fmt(a.get("force")) if a["rmse"] else a["status"],
        (_fmt(b.get("direct")) if b["rmse"] else b["status"]) if b.get("direct", 0) is not None else "–",
        (_fmt(a.get("direct")) if a["rmse"] else a["status"]) if a.get("direct", 0) is not None else "–",
        _fmt(row["controller_ms"]),
        _fmt(row["run_wall_s"]),
        _fmt(row["ilc_wall_s"]),
        str(row["ilc_rollouts"] if row["ilc_rollouts"] is not None else "–"),
    ]


def _paper_cells(row: dict) -> list[str]:
    p = row["paper"]
    ms = None if p["controller_s"] is None else p["controller_s"] * 1e3
    return [
        row["robot"],
        f"{row['trajectory']} (paper)",
        *_paper_rmse(p["rmse_before"], p["fail_before_time"]),
        *_paper_rmse(p["rmse_after"], None),
        _fmt(p["force_before"])
        if p["force_before"] is not None
        else ("Fail" if p["rmse_before"] is None else "–"),
        _fmt(p["force_after"]),
        _fmt(p["direct_before"])
        if p["direct_before"] is not None
        else ("Fail" if p["rmse_before"] is None and p["direct_after"] is not None else "–"),
        _fmt(p["direct_after"]),
        _fmt(ms),
        "–",
        _fmt(p["net_s"]) + " (Net)" if p["net_s"] is not None else "–",
        "–",
    ]


def write_tables(
    out: Path, rows: list[dict], study: StudySettings, quick: bool, overrides: list[str] | None = None
) -> None:
    """DIR/table4.csv (ours and the paper's rows) and DIR/table4.md (side by side)."""
    lines = [",".join(["source", *COLUMNS])]
    for row in rows:
        lines.append(",".join(["ours", *(f'"{c}"' for c in _cells(row))]))
        lines.append(",".join(["paper", *(f'"{c}"' for c in _paper_cells(row))]))
    step("write table4.csv")
    (out / "table4.csv").write_text("\n".join(lines) + "\n")
    header = [
        "robot", "trajectory", "RMSE x before", "y", "z", "RMSE x after", "y", "z", "‖f‖ before [N]",
        "‖f‖ after", "‖τ‖ before", "‖τ‖ after", "controller [ms/tick]", "run wall [s]", "ILC wall [s]", "rollouts",
    ]  # fmt: skip
    md = [
        f"# {study.name}: robustness with noisy feedback (TCST 2023 Table IV){' — QUICK MODE' if quick else ''}",
        "",
        f"Feedback: {study.feedback.mode}, cable-length noise σ = {study.feedback.length_noise * 1e3:g} mm; "
        f"ILC: pattern search, {study.quick_iterations if quick else study.ilc_iterations} iteration(s), "
        f"normalisation {study.normalization}. RMSE in m, forces in N. Paper rows follow ours; the paper's "
        "'Net' time is undefined there and shown in the ILC-wall column."
        + (f" Overrides: {', '.join(overrides)}." if overrides else ""),
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for row in rows:
        md.append("| " + " | ".join(_cells(row)) + " |")
        md.append("| " + " | ".join(_paper_cells(row)) + " |")
        if row["error"]:
            md.append(
                f"| {row['robot']} | {row['trajectory']}: error: {row['error']} |" + " |" * (len(header) - 2)
            )
    step("write table4.md")
    (out / "table4.md").write_text("\n".join(md) + "\n")
