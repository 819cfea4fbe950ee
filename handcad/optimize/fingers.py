"""Eq. 1: a 2-link robot finger against the 3-link human finger, by exact polygon areas.

J(w1, w2) = A_{H,R} - A_{H,notR} = 2 area(H n R) - area(H), with robot links
l1 = w1 L, l2 = w2 L and L the human proximal + middle + distal length.
A 2R workspace is the image of its joint box's boundary (a simple closed
curve for a one-sided elbow range); the human 3-link workspace is the union
of such regions over slices of the DIP angle.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import shapely

from handcad.core.errors import InputError
from handcad.design.linkmin import DEFAULT, LINK_MARGIN_MM, LinkSection, shortest_links
from handcad.optimize.cem import CEMSettings, cem

EDGE_SAMPLES = 48        # points along each edge of a joint box's boundary
DIP_SLICES = 41          # slices of the human DIP range in the union


def _box_boundary(r1, r2, n=EDGE_SAMPLES):
    """Joint-box boundary (deg) traversed once: (4n, 2) of (q1, q2)."""
    (a1, b1), (a2, b2) = r1, r2
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    edges = [(a1 + (b1 - a1) * t, np.full(n, a2)), (np.full(n, b1), a2 + (b2 - a2) * t),
             (b1 - (b1 - a1) * t, np.full(n, b2)), (np.full(n, a1), b2 - (b2 - a2) * t)]
    return np.concatenate([np.stack(e, axis=1) for e in edges])


def two_link_ring(l1, l2, r1, r2, offset_deg=0.0, n=EDGE_SAMPLES):
    """Tip boundary (..., 4n, 2) in the finger plane (palmar s, along v) for links l1, l2 (..., )."""
    q = np.radians(_box_boundary(r1, r2, n))
    q1, q12 = q[:, 0], q[:, 0] + q[:, 1] + np.radians(offset_deg)
    l1 = np.asarray(l1, dtype=float)[..., None]
    l2 = np.asarray(l2, dtype=float)[..., None]
    s = l1 * np.sin(q1) + l2 * np.sin(q12)
    v = l1 * np.cos(q1) + l2 * np.cos(q12)
    return np.stack([s, v], axis=-1)


def human_workspace(phalanges, human_ranges) -> shapely.Geometry:
    """Union over DIP slices of the (MCP, PIP) regions of a 3-link human finger."""
    lp, lm, ld = phalanges
    polys = []
    for q3 in np.radians(np.linspace(*human_ranges.dip, DIP_SLICES)):
        eff = lm + ld * np.exp(1j * q3)                 # middle + distal as one link
        ring = two_link_ring(lp, abs(eff), human_ranges.mcp, human_ranges.pip, np.degrees(np.angle(eff)))
        polys.append(shapely.make_valid(shapely.Polygon(ring)))
    return shapely.unary_union(polys)


@dataclass(frozen=True)
class FingerObjective:
    """Eq. 1 for one finger, vectorized over W (m, 2)."""
    human: shapely.Geometry
    total_mm: float
    robot_proximal: tuple[float, float]
    robot_distal: tuple[float, float]

    def robot(self, W):
        W = np.atleast_2d(W)
        rings = two_link_ring(W[:, 0] * self.total_mm, W[:, 1] * self.total_mm, self.robot_proximal, self.robot_distal)
        return shapely.make_valid(shapely.polygons(rings))

    def __call__(self, W) -> np.ndarray:
        inter = shapely.area(shapely.intersection(self.robot(W), self.human))
        return 2.0 * inter - self.human.area


def finger_objective(human_finger, human_ranges, ranges) -> FingerObjective:
    """Eq. 1 for a human finger (its joint ranges ``human_ranges``) and the robot's joint ``ranges``."""
    return FingerObjective(human=human_workspace(human_finger.phalanges, human_ranges), total_mm=human_finger.length,
                           robot_proximal=ranges.finger_proximal, robot_distal=ranges.finger_distal)


def optimize_finger(human_finger, human_ranges, ranges, rng, settings: CEMSettings = CEMSettings(),
                    section: LinkSection = DEFAULT):
    """Run Algorithm 1 for one finger: returns (l1, l2, J, result). The links are bounded below by the shortest
    the printed finger can make (:func:`handcad.design.linkmin.shortest_links` plus ``LINK_MARGIN_MM``)."""
    obj = finger_objective(human_finger, human_ranges, ranges)
    need = np.array(shortest_links(ranges.finger_proximal[1], ranges.finger_distal[1], section)) + LINK_MARGIN_MM
    if np.any(need >= obj.total_mm):
        raise InputError("hand_length_mm", round(obj.total_mm, 2), f"a finger of {obj.total_mm:.1f} mm cannot hold "
                         f"links of at least {need[0]:.2f} + {need[1]:.2f} mm (the printed joints' wedges)")
    state = copy.deepcopy(rng.bit_generator.state)
    res = cem(obj, 2, rng, settings)
    if np.any(res.w_best * obj.total_mm < need):
        # the search's optimum is not buildable: search again, bounded (from the same random state). Where the
        # bound does not bind, the unbounded optimum is the bounded one: the designs stay as they were.
        rng.bit_generator.state = state
        res = cem(obj, 2, rng, settings, lower=need / obj.total_mm)
    return res.w_best[0] * obj.total_mm, res.w_best[1] * obj.total_mm, res.j_best, res
