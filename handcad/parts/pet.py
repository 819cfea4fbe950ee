"""The laser-cut PET insert: a sheet in the sandwich, dorsal of the strip, spanning the joints.

Stiff in its plane, it stops lateral and torsional bending of the flexures;
thin, it bends with them. Its shape is the extruded outline; the outline
(mm, sheet plane = local X (u) and Z (v)) is what is cut.

A finger's sheet has a window across the base joint's free length (``relief`` = (z_lo, z_hi, rail)):
only two side rails of width ``rail`` cross it, so the base joint's stiffness is mostly the notched TPU's
and the base joint bends before the distal one (the paper's Fig. 7e), while the rails still resist twist.
"""
from __future__ import annotations

from handcad.parts.geometry import box, cut


def _rect(u0, u1, v0, v1):
    return [(u0, v0), (u1, v0), (u1, v1), (u0, v1), (u0, v0)]


def pet_outline(width, z0, z1, relief=None):
    """Closed outline polyline(s) in the sheet plane (u = X, v = Z), mm: the sheet, and the relief window
    (a ring inside, even-odd) when given."""
    rings = [_rect(-width / 2, width / 2, z0, z1)]
    if relief is not None:
        lo, hi, rail = relief
        rings.append(_rect(-width / 2 + rail, width / 2 - rail, lo, hi))
    return rings


def pet_shape(width, thickness, y0, z0, z1, relief=None):
    """The sheet as a solid: outline extruded along Y from y0 by thickness."""
    sheet = box(-width / 2, width / 2, y0, y0 + thickness, z0, z1)
    if relief is None:
        return sheet
    lo, hi, rail = relief
    over = 0.5                                   # the window tool reaches past the sheet's faces
    return cut(sheet, box(-width / 2 + rail, width / 2 - rail, y0 - over, y0 + thickness + over, lo, hi))
