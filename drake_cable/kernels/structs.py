"""Bundles of arrays passed to a kernel as one argument (numba ``StructRef``).

A kernel call costs ~65 ns per array argument to unbox; a tick's kernels read 20-50 arrays, so
each is passed one or two bundles built once per robot (the static tables, the output and
scratch arrays), which unbox in ~0.5 µs. The bundle's fields are the same numpy arrays the
caller holds (no copies): a kernel's writes are seen through them.

Attribute access from Python on a bundle is slow (a compiled getter per access); Python code
keeps its own references to the arrays instead.

Construction from Python goes through a constructor compiled with ``cache=True`` in the module
that defines the bundle (:func:`use_constructor`): numba's own Python-side constructor is compiled
afresh in every process without a disk cache (measured: ~3.3 s of a hardware run's start-up for
the seven bundles), the cached one loads in milliseconds.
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


def use_constructor(proxy, constructor) -> None:
    """Build ``proxy`` instances from Python with ``constructor``: an ``njit(cache=True)``
    function at module level beside the bundle's definition whose body is
    ``return <Proxy>(*fields)`` (in compiled code that is numba's constructor of the bundle)."""
    proxy.__new__ = staticmethod(lambda cls, *fields: constructor(*fields))
