"""Output folders written as a whole: a run's, an ILC's or a study's files are one *set*, and a
crash, a kill or a full disk at any point leaves either the old complete set or the new one.

:class:`OutputSet` writes a set into a temporary folder beside the output folder
(``PARENT/.NAME.tmp-PID-TOKEN``), writes ``manifest.json`` last (the kind of set and every file
with its size), flushes every file to disk and then swaps the temporary folder with the output
folder in one atomic rename (Linux ``renameat2(RENAME_EXCHANGE)``; a first set is a plain
``rename``). The old set, now under the temporary name, is removed. A failure before the swap
removes the temporary folder and keeps the old set; an ``OSError`` (disk full, file too large,
read-only) becomes an :class:`~drake_cable.errors.OutputError` of one line.

Where the exchange is not available (another OS, a file system without it) the swap takes two
renames: the old set moves to ``.NAME.old-PID-TOKEN``, then the new one into place; a process
killed between the two leaves no ``NAME`` but the old set beside it, which the next writer (or
:func:`prepare_folder`) puts back.

Temporary folders of a killed process are removed by the next writer of the same folder (those
of a live process are left alone). A folder that holds anything else than a set of the same
kind, or the files an older drake-cable wrote there (``legacy``), is refused: a set replaces the
whole folder, so ``--out .`` must never swap away someone's files.

``STEP_HOOK``, when set, is called with the name of every write and rename step (tests kill the
process there).
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import secrets
import shutil
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

from drake_cable.errors import OutputError

__all__ = [
    "ERROR_LOG",
    "MANIFEST",
    "OutputSet",
    "STEP_HOOK",
    "check_writable_folder",
    "prepare_folder",
    "read_manifest",
    "set_problems",
    "step",
]

MANIFEST = "manifest.json"
#: The traceback of an unexpected error (the command line writes it; not part of any set).
ERROR_LOG = "drake-cable-error.log"
_TEMP = re.compile(r"^\.(?P<name>.+)\.(?P<what>tmp|old)-(?P<pid>\d+)-[0-9a-f]{8}$")

#: Called with each step's name ("run: write trace.npz", "run: swap", …); None in normal use.
STEP_HOOK: Callable[[str], None] | None = None


_last_step = ""


def step(name: str) -> None:
    """Mark a write or rename step (see ``STEP_HOOK``; an error names the last one)."""
    global _last_step
    _last_step = name
    if STEP_HOOK is not None:
        STEP_HOOK(name)


# ---------------------------------------------------------------------------------- the folder


_KIND_NAMES = {"run": "a run", "ilc": "an ILC", "study": "a study"}


def _a(kind: str) -> str:
    return _KIND_NAMES.get(kind, f"a {kind}")


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_writable_folder(folder: str | Path, what: str = "output folder", *, create: bool = True) -> Path:
    """``folder`` is a directory in which files can be created, or (not there yet) can be
    created: its nearest existing ancestor is a directory that takes new entries. ``create``:
    also create it. Raises :class:`OutputError` naming it."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{what} {folder}: exists and is not a folder", hint="choose another --out")
    ancestor = folder
    while not (ancestor.exists() or ancestor.is_symlink()) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"{what} {folder}: {ancestor} is not a folder", hint="choose another --out")
    try:
        probe = ancestor / f".drake-cable-probe-{os.getpid()}-{secrets.token_hex(4)}"
        probe.mkdir()
        probe.rmdir()
        if create:
            folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(
            f"{what} {folder}: cannot create files in {ancestor} ({_reason(exc)})",
            hint="choose another --out",
        ) from None
    return folder


def read_manifest(folder: str | Path) -> dict | None:
    """The manifest of a set folder, or None (no manifest, or not a readable one)."""
    try:
        data = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("kind"), str) else None


def _own_temps(out: Path) -> list[tuple[Path, str, int]]:
    """(path, "tmp" or "old", pid) of the temporary folders beside ``out``."""
    found = []
    try:
        entries = list(out.parent.iterdir())
    except OSError:
        return found
    for entry in entries:
        m = _TEMP.match(entry.name)
        if m and m["name"] == out.name:
            found.append((entry, m["what"], int(m["pid"])))
    return found


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return False  # ours, but not in use: this process writes one set of a folder at a time
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # exists, another user's
    return True


def _recover(out: Path) -> None:
    """Put back an old set a two-rename swap left beside ``out``; remove dead writers' temps."""
    temps = [(p, what) for p, what, pid in _own_temps(out) if not _alive(pid)]
    if not out.exists():
        olds = sorted((p for p, what in temps if what == "old"), key=lambda p: p.stat().st_mtime)
        if olds:
            os.rename(olds[-1], out)
    for path, _ in temps:
        if path.exists():
            shutil.rmtree(path, ignore_errors=True)


def _entries(out: Path) -> list[Path]:
    return [p for p in out.iterdir() if p.name not in (MANIFEST, ERROR_LOG) and not _TEMP.match(p.name)]


def prepare_folder(
    out: str | Path, kind: str, legacy: Callable[[Path], bool] | None = None, what: str = "output folder"
) -> Path:
    """Check ``out`` before a command computes anything: it is (or can be created as) a folder
    beside which files can be created, and it is empty, a set of ``kind`` or holds only files
    ``legacy`` accepts (an older drake-cable's). Puts back an old set a killed two-rename swap left
    beside it and removes dead writers' temporary folders. Creates nothing; returns the folder's
    absolute path (a symbolic link's target)."""
    given = out
    out = Path(os.path.realpath(out) if Path(out).is_symlink() else os.path.abspath(out))
    cwd = Path.cwd()
    if out == cwd or out in cwd.parents:
        raise OutputError(
            f"{what} {given}: is the current folder or holds it (its contents are replaced as a whole)",
            hint="name a folder inside it, e.g. --out runs/NAME",
        )
    if out.exists() and not out.is_dir():
        raise OutputError(f"{what} {out}: exists and is not a folder", hint="choose another --out")
    check_writable_folder(out.parent, f"{what} {out}: the parent folder", create=False)
    try:
        _recover(out)
    except OSError as exc:
        raise OutputError(f"{what} {out}: cannot tidy up after an earlier run ({_reason(exc)})") from None
    if not out.exists():
        return out
    manifest = read_manifest(out)
    if manifest is not None:
        if manifest["kind"] != kind:
            raise OutputError(
                f"{what} {out}: holds the outputs of {_a(manifest['kind'])}, not of {_a(kind)}",
                hint="choose another --out",
            )
        return out
    try:
        entries = _entries(out)
    except OSError as exc:
        raise OutputError(f"{what} {out}: cannot list it ({_reason(exc)})") from None
    foreign = [p.name for p in entries if legacy is None or not legacy(p)]
    if foreign:
        shown = ", ".join(sorted(foreign)[:3]) + (" …" if len(foreign) > 3 else "")
        raise OutputError(
            f"{what} {out}: holds files that are not the outputs of {_a(kind)} ({shown}); "
            "its contents would be replaced",
            hint="choose an empty or new folder for --out",
        )
    return out


# ---------------------------------------------------------------------------------- the set


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync(path: Path, directory: bool = False) -> None:
    fd = os.open(path, os.O_RDONLY | (os.O_DIRECTORY if directory else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _listing(root: Path) -> tuple[dict, dict]:
    """({relative file: bytes}, {relative folder: kind}) of a set folder; nested sets (a folder
    with its own manifest) are named, not listed."""
    files, sets = {}, {}

    def walk(folder: Path, rel: str) -> None:
        for entry in sorted(folder.iterdir()):
            if _TEMP.match(entry.name):
                continue  # a nested set's temporary folder
            name = f"{rel}{entry.name}"
            if entry.is_dir() and not entry.is_symlink():
                nested = read_manifest(entry)
                if nested is not None:
                    sets[name] = nested["kind"]
                else:
                    walk(entry, name + "/")
            elif not (rel == "" and entry.name in (MANIFEST, ERROR_LOG)):
                files[name] = entry.stat().st_size

    walk(root, "")
    return files, sets


def set_problems(folder: str | Path, kind: str | None = None) -> list[str]:
    """What is wrong with the set in ``folder`` (empty: complete): a missing or unreadable
    manifest, another kind, a file missing, of another size or not named, a nested set broken.
    A nested set the manifest does not name (written into the folder later, e.g. a study's case
    in progress) is checked on its own."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    if manifest is None:
        return [f"{folder}: no readable {MANIFEST}"]
    if kind is not None and manifest["kind"] != kind:
        return [f"{folder}: {_a(manifest['kind'])}, not {_a(kind)}"]
    problems = []
    files, sets = _listing(folder)
    expected_files, expected_sets = manifest.get("files", {}), manifest.get("sets", {})
    for name, size in expected_files.items():
        if name not in files:
            problems.append(f"{folder}: {name} missing")
        elif files[name] != size:
            problems.append(f"{folder}: {name} has {files[name]} bytes, the manifest says {size}")
    problems += [f"{folder}: {name} not in the manifest" for name in files if name not in expected_files]
    for name, nested_kind in expected_sets.items():
        problems += set_problems(folder / name, nested_kind)
    for name, nested_kind in sets.items():
        if name not in expected_sets:
            problems += set_problems(folder / name, nested_kind)
    return problems


class OutputSet:
    """``with OutputSet(out, "run") as s:`` write the files into ``s.path``; on leaving the block
    the set replaces ``out`` as a whole (see the module docstring).

    Args:
        out: the output folder.
        kind: ``run``, ``ilc``, ``study``: a folder of one kind is never replaced by another.
        legacy: accepts a file or folder an older drake-cable wrote into ``out`` (no manifest).
        carry: top-level entries of the old set to carry into the new one (hard links: files are
            never written in place, so old and new share them safely); ``s.path`` holds them on
            entering the block. The block must not rewrite them.
        info: extra manifest fields (e.g. a study's finished cases).
    """

    def __init__(
        self,
        out: str | Path,
        kind: str,
        *,
        legacy: Callable[[Path], bool] | None = None,
        carry: Iterable[str] = (),
        info: dict | None = None,
    ):
        self.out = Path(out)
        self.kind = kind
        self.legacy = legacy
        self.carry = list(carry)
        self.info = dict(info or {})
        self.path: Path | None = None

    def __enter__(self) -> OutputSet:
        self.out = prepare_folder(self.out, self.kind, self.legacy)
        self.path = self.out.parent / f".{self.out.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            step(f"{self.kind}: begin")
            self.out.parent.mkdir(parents=True, exist_ok=True)
            self.path.mkdir()
            for name in self.carry:
                src = self.out / name
                if src.is_dir():
                    shutil.copytree(src, self.path / name, symlinks=True, copy_function=_link_or_copy)
                elif src.exists():
                    _link_or_copy(str(src), str(self.path / name))
        except BaseException as exc:
            self._discard()
            self._raise_output_error(exc)
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is not None:
            self._discard()
            self._raise_output_error(exc)
            return False
        try:
            self._commit()  # raises only before the swap
        except BaseException as error:
            self._discard()
            self._raise_output_error(error)
            raise
        return False

    def _raise_output_error(self, exc: BaseException) -> None:
        if isinstance(exc, OSError):
            if exc.filename:
                where = str(exc.filename)
                if self.path is not None and where.startswith(str(self.path)):
                    where = where[len(str(self.path)) + 1 :] or "the folder"
            else:
                where = _last_step.removeprefix(f"{self.kind}: ").removeprefix("write ")
            raise OutputError(
                f"{self.out}: cannot write the outputs of {_a(self.kind)} ({_reason(exc)}: {where}); "
                "the folder keeps its previous outputs"
            ) from None

    def _discard(self) -> None:
        if self.path is not None and self.path.exists():
            shutil.rmtree(self.path, ignore_errors=True)

    def _commit(self) -> None:
        step(f"{self.kind}: write {MANIFEST}")
        files, sets = _listing(self.path)
        manifest = {"kind": self.kind, "version": 1, **self.info, "files": files, "sets": sets}
        (self.path / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
        for folder, _, names in os.walk(self.path):
            for name in names:
                _fsync(Path(folder) / name)
            _fsync(Path(folder), directory=True)
        step(f"{self.kind}: swap")
        if not self.out.exists():
            os.rename(self.path, self.out)
        elif not _exchange(self.path, self.out):
            old = self.out.parent / f".{self.out.name}.old-{os.getpid()}-{secrets.token_hex(4)}"
            os.rename(self.out, old)
            step(f"{self.kind}: swap (second rename)")
            os.rename(self.path, self.out)
            os.rename(old, self.path)
        # the new set is in place: nothing below may fail the command
        try:
            _fsync(self.out.parent, directory=True)
        except OSError:
            pass
        step(f"{self.kind}: remove the old set")
        self._discard()
