"""A kernel's compiled entry point computes what its dispatcher computes, for the types it was
specialised for."""

import numpy as np
from numba import njit

from drake_cable.kernels.entry import compiled_entry


@njit(cache=False)
def _scaled_sum_into(x, scale, out):
    total = 0.0
    for i in range(x.shape[0]):
        out[i] = scale * x[i]
        total += out[i]
    return total


def test_the_entry_point_returns_and_writes_what_the_dispatcher_does():
    rng = np.random.default_rng(3)
    x = rng.normal(size=7)
    entry = compiled_entry(_scaled_sum_into, np.zeros(7), 1.0, np.zeros(7))
    out_entry, out_dispatch = np.zeros(7), np.zeros(7)
    assert entry(x, 2.5, out_entry) == _scaled_sum_into(x, 2.5, out_dispatch)
    np.testing.assert_array_equal(out_entry, out_dispatch)
    np.testing.assert_array_equal(out_entry, 2.5 * x)


def test_the_entry_point_is_the_dispatchers_specialisation_for_the_example_types():
    entry = compiled_entry(_scaled_sum_into, np.zeros(3), 1.0, np.zeros(3))
    (signature,) = [
        s for s in _scaled_sum_into.signatures if _scaled_sum_into.overloads[s].entry_point is entry
    ]
    assert [str(t) for t in signature] == ["array(float64, 1d, C)", "float64", "array(float64, 1d, C)"]
