"""What the kernel tests of the hand-written loops share: the tolerance against the numpy
(BLAS/LAPACK) products they replaced."""

import numpy as np

#: Largest difference allowed, relative to the largest entry of the reference.
RTOL = 1e-12


def assert_close(new, ref):
    """|new − ref| ≤ 1e-12 · max(|ref|) (max(|ref|) > 0)."""
    new, ref = np.atleast_1d(np.asarray(new, float)), np.atleast_1d(np.asarray(ref, float))
    scale = np.max(np.abs(ref))
    assert scale > 0.0
    assert np.max(np.abs(new - ref)) <= RTOL * scale, np.max(np.abs(new - ref)) / scale
