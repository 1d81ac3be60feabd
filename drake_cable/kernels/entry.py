"""A kernel's compiled entry point for one fixed set of argument types, called without
numba's per-call dispatch.

Every call of an ``@njit`` function from Python first resolves the numba type of each argument
and looks up the matching specialisation (~0.5 µs with a bundle argument, measured on the cable
force system's kernel: 0.79 µs through the dispatcher against 0.30 µs through the entry point
for an empty kernel of the same four arguments). A call site that runs tens of thousands of
times per run with arguments of types that never change (the cable force system: two calls
per integrator step) can skip that step by calling the specialisation's entry point directly.
The entry point still unboxes its arguments; it does not check their types, so it must only
ever be called with arguments of exactly the types it was compiled for.
"""

from __future__ import annotations

__all__ = ["compiled_entry"]


def compiled_entry(kernel, *example_args):
    """The entry point of ``kernel`` (an ``@njit`` dispatcher) specialised for the numba types
    of ``example_args`` (compiled, or loaded from numba's cache, now; ``example_args`` are not
    passed to the kernel). Calling it with arguments of other types is undefined behaviour."""
    return kernel.compile(tuple(kernel.typeof_pyval(a) for a in example_args))
