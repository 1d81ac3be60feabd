"""Distances between line segments (cables and links treated as segments, TCST 2023 §V.C.2,
after Lumelsky 1985), compiled with numba because there are up to ~50 pairs per tick.

The closest points of segments P(s) = P0 + s(P1 − P0) and Q(t) = Q0 + t(Q1 − Q0), s, t ∈ [0, 1],
follow Ericson's clamped closed form (Real-Time Collision Detection, §5.1.9); degenerate
(zero-length) segments are points.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_EPS = 1e-14


@njit(cache=True)
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@njit(cache=True)
def _closest_parameters(P0, P1, Q0, Q1):
    u0, u1, u2 = P1[0] - P0[0], P1[1] - P0[1], P1[2] - P0[2]
    v0, v1, v2 = Q1[0] - Q0[0], Q1[1] - Q0[1], Q1[2] - Q0[2]
    w0, w1, w2 = P0[0] - Q0[0], P0[1] - Q0[1], P0[2] - Q0[2]
    a = u0 * u0 + u1 * u1 + u2 * u2
    e = v0 * v0 + v1 * v1 + v2 * v2
    f = v0 * w0 + v1 * w1 + v2 * w2
    if a <= _EPS and e <= _EPS:
        return 0.0, 0.0
    if a <= _EPS:
        return 0.0, _clamp01(f / e)
    c = u0 * w0 + u1 * w1 + u2 * w2
    if e <= _EPS:
        return _clamp01(-c / a), 0.0
    b = u0 * v0 + u1 * v1 + u2 * v2
    denom = a * e - b * b
    s = _clamp01((b * f - c * e) / denom) if denom > _EPS * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        return _clamp01(-c / a), 0.0
    if t > 1.0:
        return _clamp01((b - c) / a), 1.0
    return s, t


@njit(cache=True)
def segment_distances_into(P0, P1, Q0, Q1, dist, s_out, t_out):
    """Write the distances (k,) of k segment pairs and the parameters s, t (k,) of their closest
    points P0 + s(P1 − P0), Q0 + t(Q1 − Q0) (P0, P1, Q0, Q1: (k, 3) end points [m])."""
    for i in range(P0.shape[0]):
        s, t = _closest_parameters(P0[i], P1[i], Q0[i], Q1[i])
        d0 = P0[i, 0] + s * (P1[i, 0] - P0[i, 0]) - Q0[i, 0] - t * (Q1[i, 0] - Q0[i, 0])
        d1 = P0[i, 1] + s * (P1[i, 1] - P0[i, 1]) - Q0[i, 1] - t * (Q1[i, 1] - Q0[i, 1])
        d2 = P0[i, 2] + s * (P1[i, 2] - P0[i, 2]) - Q0[i, 2] - t * (Q1[i, 2] - Q0[i, 2])
        dist[i] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        s_out[i] = s
        t_out[i] = t


@njit(cache=True)
def segment_distances(P0, P1, Q0, Q1):
    """Distances between k segment pairs.

    Args:
        P0, P1, Q0, Q1: (k, 3) end points of the first and second segment of each pair [m].

    Returns:
        (distance (k,), s (k,), t (k,)): the minimum distance and the parameters of the
        closest points P0 + s(P1 − P0), Q0 + t(Q1 − Q0).
    """
    k = P0.shape[0]
    dist = np.empty(k)
    s_out = np.empty(k)
    t_out = np.empty(k)
    segment_distances_into(P0, P1, Q0, Q1, dist, s_out, t_out)
    return dist, s_out, t_out


def segment_distance(P0, P1, Q0, Q1) -> tuple[float, float, float]:
    """Distance and closest-point parameters (s, t) of one pair of segments."""
    d, s, t = segment_distances(
        np.atleast_2d(np.asarray(P0, float)),
        np.atleast_2d(np.asarray(P1, float)),
        np.atleast_2d(np.asarray(Q0, float)),
        np.atleast_2d(np.asarray(Q1, float)),
    )
    return float(d[0]), float(s[0]), float(t[0])
