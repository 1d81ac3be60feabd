"""Avoidance of cable-link (and link-link) interference (TCST 2023 §V.C.2).

Cables and links are line segments: every cable segment (base end → distal end; a pulley
cable's segment starts at the pulley's leaving point A) and each body's ``segment`` from the
model file. h(q) = δ_min(q), the smallest segment-segment distance over

* every cable segment × every body in ``cable_bodies`` (SpiderArm: 8 cables × the 6 UR3 links
  = 48 pairs), and
* every pair in ``body_pairs`` (FASTKIT: the platform point to each base post).

Bodies a cable attaches to should not be listed (the distance is 0 at the attachment). All
segments of multi-segment cables are checked (CASPR checks only the first).

∇δ_min is analytic for the closest pair: with closest points p (on the first segment, at s)
and q (second segment, at t) and n̂ = (p − q)/δ, ∇δ = n̂ᵀ(J_p − J_q), J_p = (1 − s)J_P0 + s J_P1
(envelope theorem; exact wherever the closest pair and its closest points are unique).
The weight is the paper's sigmoid w = 1/(1 + exp(λ_w (δ_min − ε_buf))).
"""

import numpy as np

from drake_cable.config.controller import InterferenceSettings
from drake_cable.control.avoidance import AvoidanceTerm, hard_row_fields
from drake_cable.kernels import avoidance as kernels
from drake_cable.kernels.entry import WorkspaceEntry


class InterferenceAvoidance(AvoidanceTerm):
    """h(q) = δ_min(q); see the module docstring."""

    name = "interference"
    diagnostic_h = "delta_min"
    diagnostic_weight = "interference_weight"
    detail_key = "pair"

    def __init__(self, robot, settings: InterferenceSettings, period: float, form: str = "paper"):
        self.form = form  # "paper" or "caspr" (see drake_cable.control.avoidance)
        self.robot = robot
        self.settings = settings
        self.period = period
        names = robot.link_segment_bodies
        for where, bodies in (
            ("cable_bodies", settings.cable_bodies),
            ("body_pairs", [b for pair in settings.body_pairs for b in pair]),
        ):
            for body in bodies:
                if body not in names:
                    raise ValueError(
                        f"interference.{where}: body {body!r} has no segment in the model (bodies with "
                        f"segments: {', '.join(names)})"
                    )
        for pair in settings.body_pairs:
            if len(pair) != 2:
                raise ValueError(f"interference.body_pairs: expected [body_a, body_b], got {pair}")
        n_seg = len(robot.cable_tables.segment_cable)
        # Pair tables: first segment (a cable segment index, or a link index when the pair is
        # link-link) and second segment (always a link index).
        cable_seg, cable_link = [], []
        for k in (names.index(b) for b in settings.cable_bodies):
            for s in range(n_seg):
                cable_seg.append(s)
                cable_link.append(k)
        self._cable_seg = np.array(cable_seg, dtype=np.int64)
        self._cable_link = np.array(cable_link, dtype=np.int64)
        self._pair_a = np.array([names.index(a) for a, _ in settings.body_pairs], dtype=np.int64)
        self._pair_b = np.array([names.index(b) for _, b in settings.body_pairs], dtype=np.int64)
        self._pairs = (self._cable_seg, self._cable_link, self._pair_a, self._pair_b)
        self.n_pairs = len(cable_seg) + len(self._pair_a)
        if self.n_pairs == 0:
            raise ValueError("interference: enabled but no cable_bodies or body_pairs configured")
        self._link_names = names
        t = robot.cable_tables.kernel
        tree = robot.kinematic_tree.kernel
        k = self.n_pairs
        n = robot.n
        self.kernel_data = kernels.InterferenceData(
            self._cable_seg,
            self._cable_link,
            self._pair_a,
            self._pair_b,
            t.segment_start,
            t.segment_end,
            t.point_kind,
            t.slot_next,
            t.slot_F,
            t.slot_axis,
            t.slot_radius,
            np.array([tree.joint_of(b) for b in names], dtype=np.int64),
            tree.revolute,
            tree.ancestor_or_self,
            float(settings.buffer),
            float(settings.lambda_w),
            *hard_row_fields(settings),
            float(settings.k1),
            float(period),
            form == "caspr",
            *(np.zeros((k, 3)) for _ in range(4)),
            np.zeros(k),
            np.zeros(k),
            np.zeros(k),
            np.zeros((3, n)),
            np.zeros((3, n)),
            np.zeros((3, n)),
        )
        self._kernel = WorkspaceEntry(kernels.interference_into)  # no numba dispatch per tick

    def pair_label(self, index: int) -> str:
        """Human-readable name of pair ``index`` (e.g. ``cable X - forearm``)."""
        nc = len(self._cable_seg)
        if index < nc:
            cable = self.robot.cable_names[self.robot.cable_tables.segment_cable[self._cable_seg[index]]]
            return f"cable {cable} - {self._link_names[self._cable_link[index]]}"
        i = index - nc
        return f"{self._link_names[self._pair_a[i]]} - {self._link_names[self._pair_b[i]]}"

    def distances(self, cable_segments: np.ndarray, link_segments: np.ndarray):
        """(δ (n_pairs,), s, t) for the given segments (fresh arrays)."""
        return kernels.pair_distances(cable_segments, link_segments, *self._pairs)

    def _gradient(self, terms, index: int, s: float, t: float) -> np.ndarray:
        """∇δ of pair ``index`` at its closest-point parameters (module docstring)."""
        return kernels.pair_gradient(self.kernel_data, terms.buffers, index, s, t)

    def evaluate_into(self, terms, need_gradient: bool, slots, i: int) -> None:
        """δ_min, w, hard row, ∇δ_min (only if ``need_gradient`` or the hard row is imposed,
        else zeros) and q̈_a into slot ``i``; the slot's index is the closest pair."""
        self._kernel(
            terms.buffers, terms.v, self.kernel_data, terms.buffers, terms.v, bool(need_gradient), slots, i
        )
