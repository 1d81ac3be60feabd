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

__all__ = ["WorkspaceEntry", "compiled_entry"]


def compiled_entry(kernel, *example_args):
    """The entry point of ``kernel`` (an ``@njit`` dispatcher) specialised for the numba types
    of ``example_args`` (compiled, or loaded from numba's cache, now; ``example_args`` are not
    passed to the kernel). Calling it with arguments of other types is undefined behaviour."""
    return kernel.compile(tuple(kernel.typeof_pyval(a) for a in example_args))


class WorkspaceEntry:
    """``kernel`` called through the entry point for the types of the arrays of the workspace it
    was last called on.

    ``entry(first, second, *args)`` runs ``kernel(*args)``. ``first`` and ``second`` are the
    workspace's arrays among ``args`` (e.g. a tick's buffers and its q̇). While they are the very
    objects of the previous call (an identity test, cheaper than numba's dispatch), the entry
    point found then is reused; otherwise it is looked up again for the types of ``args``."""

    def __init__(self, kernel):
        self._kernel = kernel
        self._entry = None
        self.bound = (None, None)

    def __call__(self, first, second, *args):
        bound = self.bound
        if bound[0] is not first or bound[1] is not second:
            self._entry = compiled_entry(self._kernel, *args)
            self.bound = (first, second)
        return self._entry(*args)
