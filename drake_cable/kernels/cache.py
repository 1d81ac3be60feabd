"""Numba's on-disk cache of this package's kernels, kept consistent with their sources.

Numba invalidates a cached kernel when *its own* source file changes, not when a kernel it calls
and compiled into itself, in another file, does: after an edit of ``kinematics.py`` alone, the
cached ``actuation.applied_generalized_forces`` still holds the old kinematics (a wrong answer or
a crash). So the whole package's cache is dropped whenever any of its sources changed:
:func:`drop_stale_cache` compares a hash of every ``*.py`` of the folder with the one stored
beside the cache and, where they differ (or none is stored), deletes the folder's numba cache
files (``__pycache__/*.nbi``, ``*.nbc``) and stores the new hash. This package runs it once on
import, before any kernel is loaded, and so does every other package with cached kernels that
call into these (the emulator's physics), over its own sources and these; a read-only install
(nothing to write) is left as it is.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["KERNELS", "STAMP_FILE", "drop_stale_cache", "sources_hash"]

#: The file in ``__pycache__`` holding the hash of the sources the cache was compiled from.
STAMP_FILE = "kernel-sources.sha256"


#: This package's folder: the sources every cached kernel of the project may have compiled in.
KERNELS = Path(__file__).resolve().parent


def sources_hash(folders) -> str:
    """SHA-256 of the names and contents of every ``*.py`` of ``folders``, in order."""
    digest = hashlib.sha256()
    for folder in folders:
        for path in sorted(Path(folder).glob("*.py")):
            digest.update(f"{Path(folder).name}/{path.name}".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def drop_stale_cache(folder: Path, depends_on=(KERNELS,)) -> bool:
    """Delete ``folder``'s numba cache files unless they were compiled from the current sources
    of ``folder`` and of the folders its kernels call into (this package, by default); returns
    whether it deleted (or found nothing to keep). OSErrors (a read-only install, a file another
    process removed first) leave things as they are."""
    folder = Path(folder).resolve()
    cache = folder / "__pycache__"
    stamp = cache / STAMP_FILE
    current = sources_hash([folder, *(Path(f).resolve() for f in depends_on if Path(f).resolve() != folder)])
    try:
        if stamp.read_text() == current:
            return False
    except OSError:
        pass
    try:
        for path in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(current)
    except OSError:
        pass
    return True
