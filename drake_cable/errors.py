"""Exception types of drake-cable.

Every error a user can cause with bad input (a model file, a scenario, a trajectory, a
hardware fault) is raised as one of these, with a message that names the file or object,
the field and what is wrong.
"""

from __future__ import annotations


class DrakeCableError(Exception):
    """Base class of every error raised by drake-cable for bad input.

    Attributes:
        hint: how to proceed, when the message alone does not say; ``str()`` appends it after
            "; ", the command line prints it on a second line (:attr:`message` is the rest).
    """

    def __init__(self, *args, hint: str | None = None):
        super().__init__(*args)
        self.hint = hint

    @property
    def message(self) -> str:
        """The message without the hint."""
        return super().__str__()

    def __str__(self) -> str:
        return f"{self.message}; {self.hint}" if self.hint else self.message


class ModelError(DrakeCableError):
    """A robot model file is invalid.

    Attributes:
        file: the model file (or "<string>" for in-memory data).
        field: dotted path of the offending field, e.g. ``bodies[1].joint.parent``.
        reason: what is wrong with it.
    """

    def __init__(self, file: str, field: str, reason: str):
        self.file = str(file)
        self.field = field
        self.reason = reason
        super().__init__(f"{self.file}: {field}: {reason}" if field else f"{self.file}: {reason}")


class ScenarioError(DrakeCableError):
    """A scenario file or scenario object is invalid."""


class TrajectoryError(DrakeCableError):
    """A reference trajectory is invalid or cannot be followed by the robot."""


class HardwareError(DrakeCableError):
    """The link to the arm cannot be opened or used (bad device path, unreachable LCM URL, …)."""


class OutputError(DrakeCableError):
    """An output folder cannot be used or written (not a folder, not writable, another
    command's outputs, a full disk); the folder keeps its previous outputs."""
