"""Bundles of arrays passed to a kernel as one argument (numba ``StructRef``).

A kernel call costs ~65 ns per array argument to unbox; a tick's kernels read 20-50 arrays, so
each is passed one or two bundles built once per robot (the static tables, the output and
scratch arrays), which unbox in ~0.5 µs. The bundle's fields are the same numpy arrays the
caller holds (no copies): a kernel's writes are seen through them.

Attribute access from Python on a bundle is slow (a compiled getter per access); Python code
keeps its own references to the arrays instead.
"""

from __future__ import annotations

from numba import types
from numba.experimental import structref


def define_struct(name: str, fields: list[str], module: str):
    """(numba type class, Python proxy class) of a bundle with these fields; assign both to
    module-level names ``<name>Type`` and ``<name>`` of ``module`` (so that cached kernels
    find them again)."""

    def preprocess_fields(self, fields):
        return tuple((field, types.unliteral(typ)) for field, typ in fields)

    struct_type = type(f"{name}Type", (types.StructRef,), {"preprocess_fields": preprocess_fields})
    struct_type.__module__ = module
    structref.register(struct_type)
    proxy = type(name, (structref.StructRefProxy,), {})
    proxy.__module__ = module
    structref.define_proxy(proxy, struct_type, fields)
    return struct_type, proxy
