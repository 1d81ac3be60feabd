"""The emulated arm: its physics, the arm side of the protocol (real time or lock-step), and the
child process that plays it as another device."""

from pathlib import Path

from drake_cable.kernels.cache import drop_stale_cache

# its physics and status frames are cached numba kernels that compile in the package's kernels
drop_stale_cache(Path(__file__).resolve().parent)
