"""Exception types of drake-cable.

Every error a user can cause with bad input (a model file, a scenario, a trajectory, a
hardware fault) is raised as one of these, with a message that names the file or object,
the field and what is wrong. A message never grows beyond :data:`MAX_MESSAGE` characters (a
longer one is cut in the middle), so that an error can never carry an expanded huge value.
"""

from __future__ import annotations

#: Longest message of an error [characters]; the middle of a longer one is replaced by "…".
MAX_MESSAGE = 1000


def _capped(message: str) -> str:
    if len(message) <= MAX_MESSAGE:
        return message
    keep = MAX_MESSAGE // 2 - 8
    return f"{message[:keep]} … {message[-keep:]}"


class DrakeCableError(Exception):
    """Base class of every error raised by drake-cable for bad input.

    Attributes:
        hint: how to proceed, when the message alone does not say; ``str()`` appends it after
            "; ", the command line prints it on a second line (:attr:`message` is the rest).
    """

    def __init__(self, *args, hint: str | None = None):
        if len(args) == 1 and isinstance(args[0], str):
            args = (_capped(args[0]),)
        super().__init__(*args)
        self.hint = hint

    @property
    def message(self) -> str:
        """The message without the hint."""
        return super().__str__()

    def __str__(self) -> str:
        return f"{self.message}; {self.hint}" if self.hint else self.message


class InputError(DrakeCableError):
    """An input text (a file, a ``--set`` value) is invalid: ``FILE: FIELD: what is wrong``.

    Attributes:
        file: the file (or what names the text, e.g. ``"<string>"``, ``"override 'a=b'"``).
        field: dotted path of the offending field, e.g. ``bodies[1].joint.parent`` ("" for the
            whole text).
        reason: what is wrong with it.
    """

    def __init__(self, file: str, field: str, reason: str):
        self.file = str(file)
        self.field = field
        self.reason = reason
        super().__init__(f"{self.file}: {field}: {reason}" if field else f"{self.file}: {reason}")


class ModelError(InputError):
    """A robot model file is invalid (``file``, ``field``, ``reason`` as :class:`InputError`)."""


class ScenarioError(DrakeCableError):
    """A scenario file or scenario object is invalid."""

    @classmethod
    def at(cls, file: str, field: str, reason: str) -> ScenarioError:
        """``FILE: FIELD: reason`` (the form of :class:`InputError`)."""
        return cls(f"{file}: {field}: {reason}" if field else f"{file}: {reason}")


class TrajectoryError(DrakeCableError):
    """A reference trajectory is invalid or cannot be followed by the robot."""


class HardwareError(DrakeCableError):
    """The link to the arm cannot be opened or used (bad device path, unreachable LCM URL, …)."""


class CableGeometryError(DrakeCableError):
    """The cable geometry is undefined at a configuration (a segment of zero length, a swivel
    pulley's next attachment on its swivel axis or inside the pulley); names the cable."""


class OutputError(DrakeCableError):
    """An output folder cannot be used or written (not a folder, not writable, another
    command's outputs, a full disk); the folder keeps its previous outputs."""
