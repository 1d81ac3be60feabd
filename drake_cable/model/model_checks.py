"""Checks of a built robot at ``q_initial``: what a model file cannot show without a pose.

Both raise :class:`~drake_cable.errors.ModelError` naming the file, the field and the cause:

* the mass matrix must be positive definite (else some coordinate moves nothing with mass or
  inertia along or about it);
* every cable segment must have a length and every swivel pulley's next attachment must lie off
  its swivel axis and outside the pulley, otherwise the cable geometry is undefined (NaN).

Poses reached later are the run's business (a named run failure, never NaN).
"""

from __future__ import annotations

import numpy as np

from drake_cable.errors import ModelError
from drake_cable.kernels.swivel_pulley import pulley_clearance
from drake_cable.model.cable_tables import PULLEY_POINT, CableTables
from drake_cable.model.schema import RobotSpec

#: A segment shorter than this [m] at q_initial has zero length; likewise the clearances of a
#: swivel pulley's next attachment from the swivel axis and from the pulley.
GEOMETRY_TOLERANCE = 1e-9


def check_mass_matrix(spec: RobotSpec, coordinate_names: list[str], M: np.ndarray) -> None:
    """M (n, n) at q_initial must be positive definite; name the coordinates that lack inertia."""
    eig, vectors = np.linalg.eigh(M)
    if eig[0] > 1e-12 * max(eig[-1], 1e-300):
        return
    mode = np.abs(vectors[:, 0])
    names = [name for name, c in zip(coordinate_names, mode) if c > 0.3 * mode.max()]
    raise ModelError(
        spec.source,
        "bodies",
        f"the mass matrix is not positive definite at q_initial (smallest eigenvalue {eig[0]:.3g}, "
        f"along {', '.join(names)}): the bodies these coordinates move carry no mass or inertia for "
        "them, e.g. a revolute joint whose child chain has no inertia about its axis, or a chain "
        "that ends in a massless body",
    )


def _route_index(tables: CableTables, point: int) -> int:
    """The index of a point within its cable's route."""
    cable = tables.point_cable[point]
    return int(point - np.flatnonzero(tables.point_cable == cable)[0])


def geometry_problem(
    spec: RobotSpec, tables: CableTables, group_poses: np.ndarray, at: str = "q_initial"
) -> tuple[str, str] | None:
    """(field, reason) of the first cable whose geometry is undefined with the tables' groups at
    ``group_poses``, or None; ``at`` names the configuration in the reason."""
    fixed = tables.point_fixed
    for k, slot in enumerate(tables.pulley_slot):
        nxt = tables.pulley_next[k]
        g = tables.point_group[nxt]
        B = group_poses[g, :, :3] @ tables.point_local[nxt] + group_poses[g, :, 3]
        r_perp, outside = pulley_clearance(fixed[slot], tables.pulley_axis[k], tables.pulley_radius[k], B)
        if not (r_perp > GEOMETRY_TOLERANCE and outside > GEOMETRY_TOLERANCE):
            c = tables.pulley_cable[k]
            where = "on the pulley's swivel axis" if not r_perp > GEOMETRY_TOLERANCE else "inside the pulley"
            return (
                f"cables[{c}].route[1]",
                f"cable {spec.cables[c].name!r}: the body point after the swivel pulley (route[0]) lies "
                f"{where} at {at} (at {np.round(B, 6).tolist()}): the cable geometry is undefined",
            )
    points = np.array(tables.point_fixed)
    for i, g in enumerate(tables.point_group):
        if g >= 0:
            points[i] = group_poses[g, :, :3] @ tables.point_local[i] + group_poses[g, :, 3]
    for a, b, c in zip(tables.segment_start, tables.segment_end, tables.segment_cable):
        if tables.point_kind[a] == PULLEY_POINT:  # A -> B is long once B is outside the pulley
            continue
        if not np.linalg.norm(points[b] - points[a]) > GEOMETRY_TOLERANCE:
            i, j = _route_index(tables, a), _route_index(tables, b)
            return (
                f"cables[{c}].route[{j}]",
                f"cable {spec.cables[c].name!r}: route[{i}] and route[{j}] coincide at {at} "
                f"(at {np.round(points[b], 6).tolist()}): a zero-length segment",
            )
    return None


def check_cable_geometry(spec: RobotSpec, tables: CableTables, group_poses: np.ndarray) -> None:
    """Cable geometry at q_initial (``group_poses`` of the tables' groups there) must be defined."""
    problem = geometry_problem(spec, tables, group_poses)
    if problem is not None:
        raise ModelError(spec.source, *problem)
