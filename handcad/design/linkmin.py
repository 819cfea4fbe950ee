"""The shortest finger links the printed parts can make, one rule for the optimizer and the parts stage.

A link keeps its full thickness at mid-link only if the palmar wedges of its two joints (each opening
half the joint's range plus a stop margin, over half the finger's thickness) and the free flexure gap
fit in it; the distal link must also hold the tip anchor (its knot hole and axis distance from the tip)
past the distal joint's gap. The figures are the printed finger's (``handcad.parts.params.PartParams``
takes its defaults from :data:`DEFAULT`): the optimizer bounds the 2D CEM by these lengths so that it
never returns a design the parts stage must refuse.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

LINK_MARGIN_MM = 0.1      # the optimizer stays this far above the shortest buildable link


@dataclass(frozen=True)
class LinkSection:
    """The printed finger's figures that bound its link lengths, mm and degrees."""
    thickness: float = 8.0             # palmar-dorsal, the paper's figure
    joint_gap: float = 3.0             # free flexure length between link ends, at the strip plane
    stop_margin_deg: float = 2.0       # a wedge opens this much beyond half the joint range, each side
    anchor_diameter: float = 3.0       # knot hole at the tip anchor
    anchor_from_tip: float = 5.0       # anchor hole axis from the fingertip


DEFAULT = LinkSection()


def wedge_deg(range_hi_deg: float, sec: LinkSection = DEFAULT) -> float:
    """Half-angle of a joint's palmar wedge (deg)."""
    return range_hi_deg / 2 + sec.stop_margin_deg


def wedge_length(range_hi_deg: float, sec: LinkSection = DEFAULT) -> float:
    """Length along the link of a joint's palmar wedge at the outer palmar face (mm)."""
    return sec.thickness / 2 * math.tan(math.radians(wedge_deg(range_hi_deg, sec)))


def shortest_links(proximal_hi_deg: float, distal_hi_deg: float, sec: LinkSection = DEFAULT) -> tuple[float, float]:
    """(l1, l2) in mm that a finger's links must exceed: the proximal link carries both joints' wedges, the
    distal one the distal joint's wedge and the tip anchor."""
    w0, w1 = wedge_length(proximal_hi_deg, sec), wedge_length(distal_hi_deg, sec)
    need1 = 2 * (sec.joint_gap / 2 + max(w0, w1))
    need2 = max(2 * (sec.joint_gap / 2 + w1), sec.anchor_from_tip + sec.anchor_diameter + sec.joint_gap)
    return need1, need2
