"""How the command line reports errors: every error a user can cause prints one line on stderr
(``drake-cable: error: …``, plus ``hint: …`` where one helps) and exits with status 2, never a
traceback; argparse's errors too (:class:`OneLineParser`). An unexpected internal error prints
one line saying where to report it and writes its traceback to ``drake-cable-error.log`` in the
output folder (or the temporary folder when there is none), status 3. Also the argument types
of numbers (finite, positive)."""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import traceback
from pathlib import Path

from drake_cable.errors import DrakeCableError
from drake_cable.output_set import ERROR_LOG

__all__ = [
    "FOLDER_COMMANDS",
    "MAX_MESSAGE",
    "REPORT_TO",
    "OneLineParser",
    "UsageError",
    "finite_number",
    "log_internal_error",
    "one_line",
    "positive_count",
    "positive_number",
    "print_error",
    "run_guarded",
]

#: Where an unexpected error should be reported.
REPORT_TO = "the drake-cable issue tracker (attach the log file named here)"
#: The longest message printed (a message quoting a huge bad value is cut).
MAX_MESSAGE = 600


class UsageError(Exception):
    """A command line argparse refuses (printed as one line plus a hint, exit status 2)."""

    def __init__(self, prog: str, message: str):
        super().__init__(message)
        self.prog = prog


class OneLineParser(argparse.ArgumentParser):
    """argparse, its errors raised as :class:`UsageError` (one line) instead of usage + exit."""

    def error(self, message):  # argparse prints the whole usage and exits; we print one line
        raise UsageError(self.prog, message)


def positive_number(text: str) -> float:
    """A finite number above zero (durations [s])."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number above 0, got {text!r}")
    return value


def finite_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_count(text: str) -> int:
    """A whole number ≥ 1 (iterations, workers, repeats)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, got {text!r}")
    return value


def one_line(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_MESSAGE else text[: MAX_MESSAGE - 1] + "…"


def print_error(message: str, hint: str | None = None, prog: str = "drake-cable") -> int:
    print(f"{prog}: error: {one_line(message)}", file=sys.stderr)
    if hint:
        print(f"hint: {one_line(hint)}", file=sys.stderr)
    return 2


#: The commands whose ``--out`` is a folder (where an internal error's log goes).
FOLDER_COMMANDS = ("run", "ilc", "study", "try", "show")


def log_internal_error(args) -> Path | None:
    """Write the current exception's traceback to the command's output folder (created if it is
    not there yet; the log is no part of any output set, see :mod:`drake_cable.output_set`) or,
    without one or where it cannot be written, the temporary folder; returns the log's path
    (None if neither can be written)."""
    text = f"drake-cable {' '.join(sys.argv[1:]) or '(in-process call)'}\n\n{traceback.format_exc()}"
    out = getattr(args, "out", None)
    places = []
    if out and getattr(args, "command", None) in FOLDER_COMMANDS:
        places.append(Path(out) / ERROR_LOG)
    places.append(Path(tempfile.gettempdir()) / f"drake-cable-error-{os.getpid()}.log")
    for path in places:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
            return path
        except OSError:
            continue
    return None


def run_guarded(command, args) -> int:
    """``command(args)`` with every error turned into one line (see the module docstring);
    KeyboardInterrupt (also SIGTERM, see the CLI) exits with 130."""
    try:
        return command(args)
    except DrakeCableError as exc:
        return print_error(exc.message, exc.hint)
    except KeyboardInterrupt:
        print("drake-cable: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `drake-cable describe bmarm | head`
        sys.stderr.close()
        return 0
    except OSError as exc:  # the machine's refusal (a file, a device): not a bug
        where = f"{exc.filename}: " if exc.filename else ""
        return print_error(f"{where}{exc.strerror or exc}")
    except UnicodeDecodeError as exc:  # a file given is not text (loaders name the file where they can)
        return print_error(
            f"a file given is not UTF-8 text ({exc.reason} at byte {exc.start})",
            "drake-cable reads UTF-8 text (YAML, JSON, XML)",
        )
    except MemoryError:
        return print_error("out of memory")
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback in a log
        log = log_internal_error(args)
        kept = f"the traceback is in {log}" if log else "the traceback could not be written"
        print(f"drake-cable: internal error: {one_line(f'{type(exc).__name__}: {exc}')}", file=sys.stderr)
        print(f"hint: this is a bug; {kept}; please report it to {REPORT_TO}", file=sys.stderr)
        return 3
