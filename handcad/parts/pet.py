"""The laser-cut PET insert: a sheet in the sandwich, dorsal of the strip, spanning the joints.

Stiff in its plane, it stops lateral and torsional bending of the flexures;
thin, it bends with them. Its shape is the extruded outline; the outline
(mm, sheet plane = local X (u) and Z (v)) is what is cut.

A finger's sheet is relieved across the base joint's free length (``relief`` = (z_lo, z_hi, kind, keep)), so
the base joint's stiffness is mostly the notched TPU's and the base joint bends before the distal one (the
paper's Fig. 7e): ``kind`` "rails" cuts a window and leaves two side rails, each ``keep`` / 2 wide, which
still resist twist; "bridge" (a strip too narrow for a window between rails) notches both edges and leaves
one central bridge ``keep`` wide. How much PET is kept is sized by the joint-stiffness model
(:func:`handcad.parts.finger.pet_relief`).
"""
from __future__ import annotations

from handcad.parts.geometry import box, cut

RELIEF_KINDS = ("rails", "bridge")


def _rect(u0, u1, v0, v1):
    return [(u0, v0), (u1, v0), (u1, v1), (u0, v1), (u0, v0)]


def pet_outline(width, z0, z1, relief=None):
    """Closed outline polyline(s) in the sheet plane (u = X, v = Z), mm: the sheet, and the relief window
    (a ring inside, even-odd) for "rails"; the notched sheet as one ring for "bridge"."""
    if relief is None:
        return [_rect(-width / 2, width / 2, z0, z1)]
    lo, hi, kind, keep = relief
    a, b = width / 2, keep / 2
    if kind == "rails":
        return [_rect(-a, a, z0, z1), _rect(-a + b, a - b, lo, hi)]
    # "bridge": one ring, the sheet's edges notched in to +-b over [lo, hi]
    return [[(-a, z0), (a, z0), (a, lo), (b, lo), (b, hi), (a, hi), (a, z1), (-a, z1), (-a, hi), (-b, hi), (-b, lo),
             (-a, lo), (-a, z0)]]


def pet_shape(width, thickness, y0, z0, z1, relief=None):
    """The sheet as a solid: outline extruded along Y from y0 by thickness."""
    sheet = box(-width / 2, width / 2, y0, y0 + thickness, z0, z1)
    if relief is None:
        return sheet
    lo, hi, kind, keep = relief
    over = 0.5                                   # the tools reach past the sheet's faces
    a, b, y_lo, y_hi = width / 2, keep / 2, y0 - over, y0 + thickness + over
    if kind == "rails":
        return cut(sheet, box(-a + b, a - b, y_lo, y_hi, lo, hi))
    return cut(sheet, box(b, a + over, y_lo, y_hi, lo, hi), box(-a - over, -b, y_lo, y_hi, lo, hi))
