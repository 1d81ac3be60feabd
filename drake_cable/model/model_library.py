"""The bundled robot model files and how a name or path finds its file."""

from __future__ import annotations

from pathlib import Path

from drake_cable.errors import ModelError

_MODELS_DIR = Path(__file__).resolve().parents[2] / "models"


def model_directory() -> Path:
    """The folder holding the bundled robot model files."""
    if _MODELS_DIR.is_dir():
        return _MODELS_DIR
    try:  # installed (non-editable): models are shipped as the drake_cable_models package
        import drake_cable_models

        return Path(drake_cable_models.__file__).parent
    except ImportError:  # pragma: no cover - broken install
        return _MODELS_DIR


def bundled_models() -> list[str]:
    """Names of the bundled robots (``load_robot`` accepts these)."""
    d = model_directory()
    return sorted(p.name for p in d.iterdir() if (p / f"{p.name}.yaml").is_file())


def resolve_model_path(name_or_path: str | Path) -> Path:
    """A bundled robot's name (``"bmarm"``) or a path to a model file → the file path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    candidate = model_directory() / str(name_or_path) / f"{name_or_path}.yaml"
    if candidate.is_file():
        return candidate
    raise ModelError(
        str(name_or_path),
        "",
        f"no such model file and no bundled robot of that name (bundled: {', '.join(bundled_models())})",
    )
