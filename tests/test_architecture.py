"""The package's layers import only downward, nothing imports in a circle, and no project import
hides inside a function (docs/architecture.md). An AST check of every module's imports, so that a
wrong turn cannot come back unnoticed."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "drake_cable"

#: Bottom to top. A module may import modules of lower layers, and modules of its own package
#: (acyclic); nothing of a higher layer.
LAYERS = [
    ["errors", "rotations", "serialization", "realtime", "kernels"],  # base utilities, compiled kernels
    [
        "files",
        "output_set",
    ],  # untrusted input text (caps, UTF-8, YAML, JSON, typed); output folders written whole
    ["config"],  # settings: dataclasses with their checks
    ["scenario", "model", "hardware"],  # scenario files, the robot, the wire protocol
    ["trajectories", "control"],  # references; the math of one tick
    [
        "metrics",
        "plotting",
        "systems",
        "emulator",
        "visualization",
        "first_paths",
    ],  # analysis, pictures; LeafSystems; the emulated arm; a first run's candidate trajectories
    ["station", "realtime_session"],  # one station; what a hardware run adds
    ["closed_loop"],  # the loop around either station
    ["run_loop"],  # one run loop
    ["outputs"],  # a run's files
    ["runner", "learning", "first_run"],  # runs, the ILC, a first run on any model
    ["study", "bench"],  # studies, benchmarks
    ["cli_errors"],  # how the command line reports errors
    ["cli_parser"],  # the command line's arguments
    ["cli"],  # the command line
]
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}
#: Imports allowed inside functions: data packages found only in a non-editable install.
LAZY_ALLOWED = {"drake_cable_models", "drake_cable_scenarios"}


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path


def top(module: str) -> str:
    """The layer unit of a module: its first part below drake_cable."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def imports(path: Path):
    """(module imported, at module level?) for every drake_cable import of a file."""
    tree = ast.parse(path.read_text())
    module_level = {id(node) for node in tree.body}
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        for name in names:
            if name.split(".")[0] in ("drake_cable", *LAZY_ALLOWED):
                yield name, id(node) in module_level


def test_every_unit_has_a_layer():
    units = {top(m) for m, _ in modules()} - {"__init__"}
    assert units <= set(LAYER), f"give these a layer in LAYERS: {sorted(units - set(LAYER))}"


def test_imports_run_only_downward():
    known = {m for m, _ in modules()}
    wrong = []
    for module, path in modules():
        unit = top(module)
        if unit == "__init__":
            continue
        for name, _ in imports(path):
            if name.split(".")[0] != "drake_cable" or name not in known:
                continue  # "from X import name" also yields X.name, a name rather than a module
            target = top(name)
            if target == unit or target == "__init__":
                continue
            if LAYER[target] >= LAYER[unit]:
                wrong.append(f"{module} -> {name} (layer {LAYER[unit]} imports layer {LAYER[target]})")
    assert not wrong, "imports that do not run downward:\n" + "\n".join(wrong)


def test_no_import_circles():
    known = {m for m, _ in modules()}
    graph = {m: {n for n, _ in imports(p) if n in known and n != m} for m, p in modules()}
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in graph[node]:
            if state.get(nxt) == "open":
                raise AssertionError("import circle: " + " -> ".join(stack[stack.index(nxt) :] + [nxt]))
            if nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for m in graph:
        if m not in state:
            visit(m, [m])


def test_no_project_import_inside_a_function():
    hidden = [
        f"{module}: {name}"
        for module, path in modules()
        for name, at_top in imports(path)
        if not at_top and name.split(".")[0] not in LAZY_ALLOWED
    ]
    assert not hidden, "project imports inside functions:\n" + "\n".join(hidden)
