"""CadQuery shapes the digits are cut from and with: side-profile prisms, teardrop bores, cones, revolved
mouths and planar outlines (shapely polygons) extruded to sheets."""
from __future__ import annotations

import math

import cadquery as cq
import numpy as np

from handcad.parts.geometry import cylinder

SEGMENTS = 32          # polygonised circles in outlines
TEARDROP_FLANK_DEG = 55.0   # teardrop flanks from the horizontal (PrusaSlicer supports 45 deg ones)


def prism_y(points_xz, y0, y1) -> cq.Solid:
    """A plan outline (x, z) polygon extruded along y from y0 to y1."""
    wire = cq.Wire.makePolygon([cq.Vector(x, y0, z) for x, z in points_xz], close=True)
    return cq.Solid.extrudeLinear(cq.Face.makeFromWires(wire), cq.Vector(0, y1 - y0, 0))


def _perp(axis, up):
    a = axis / np.linalg.norm(axis)
    u = np.asarray(up, float) - np.dot(up, a) * a
    return a, u / np.linalg.norm(u)


def teardrop(r, p0, p1, up, flank_deg: float = TEARDROP_FLANK_DEG) -> cq.Shape:
    """A bore of radius r from p0 to p1 whose section is a teardrop pointing along ``up`` (print-up): the
    circle and its tangents at ``flank_deg`` from the horizontal meeting in a point (PrusaSlicer supports a
    45 deg flank, so the default is steeper). Printed with ``up`` up it needs no support."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    a, u = _perp(p1 - p0, up)
    v = np.cross(a, u)
    phi = math.radians(flank_deg)                  # tangent points at phi from the top
    apex = r / math.cos(phi)
    pts2 = [(-r * math.sin(phi), r * math.cos(phi)), (0.0, apex), (r * math.sin(phi), r * math.cos(phi)), (0.0, 0.0)]
    wire = cq.Wire.makePolygon([cq.Vector(*(p0 + x * v + y * u)) for x, y in pts2], close=True)
    tri = cq.Solid.extrudeLinear(cq.Face.makeFromWires(wire), cq.Vector(*(p1 - p0)))
    return cylinder(r, p0, p1).fuse(tri).clean()


def teardrop_reach(r, flank_deg: float = TEARDROP_FLANK_DEG) -> float:
    """How far a teardrop's point lies from its axis."""
    return r / math.cos(math.radians(flank_deg))


def _teardrop_wire(r, c, u, v, flank_deg, n=24):
    """A closed polygon teardrop (centre c, point along u) with n + 1 vertices, for lofts."""
    phi = math.radians(flank_deg)
    angles = np.linspace(phi, 2 * math.pi - phi, n)            # from the right tangent point round the bottom
    pts = [c + r * (math.sin(t) * v + math.cos(t) * u) for t in angles] + [c + r / math.cos(phi) * u]
    return cq.Wire.makePolygon([cq.Vector(*p) for p in pts], close=True)


def teardrop_loft(sections, p0, axis, up, flank_deg: float = TEARDROP_FLANK_DEG) -> cq.Solid:
    """A bore of varying radius (a trumpet mouth) along ``axis`` from p0: sections [(t, r)], each a teardrop of
    radius r at p0 + t axis pointing along ``up``; ruled between sections."""
    p0 = np.asarray(p0, float)
    a, u = _perp(np.asarray(axis, float), up)
    v = np.cross(a, u)
    wires = [_teardrop_wire(r, p0 + t * a, u, v, flank_deg) for t, r in sections]
    return cq.Solid.makeLoft(wires, True)


def radiused_mouth(p0, axis, r0, radius, flare_deg, up, steps: int = 8) -> cq.Solid:
    """A bore's radiused mouth at p0 on a face, the bore (radius r0) running along ``axis`` into the part: its
    wall an arc of ``radius`` tangent to the bore, opening by flare_deg at the face (a cable leaving the bore
    turns over it by up to flare_deg); teardrop sections pointing ``up``, reaching 1 mm out past the face."""
    phi = math.radians(flare_deg)
    rise = radius * math.sin(phi)
    secs = [(rise - radius * math.sin(t), r0 + radius * (1 - math.cos(t))) for t in np.linspace(0.0, phi, steps)]
    secs = [(rise + 0.3, r0)] + secs + [(-1.0, secs[-1][1])]
    return teardrop_loft(secs[::-1], p0, axis, up)


def cone(r0, r1, p0, p1) -> cq.Solid:
    """A frustum from radius r0 at p0 to r1 at p1."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    return cq.Solid.makeCone(r0, r1, float(np.linalg.norm(d)), cq.Vector(*p0), cq.Vector(*d))


def arc_sweep(r, centre, axis, start, angle_deg, up, steps: int = 12) -> cq.Shape:
    """A teardrop bore of radius r along an arc about ``axis`` through ``centre``, from the point ``start``
    through angle_deg, its section's point towards ``up`` = +-axis (a digit printed on its side: the arc lies in
    a layer's plane). The section is revolved, so its flanks stay at the teardrop's angle all along; ``steps``
    is unused (kept for the callers)."""
    c, a = np.asarray(centre, float), np.asarray(axis, float) / np.linalg.norm(axis)
    e = np.asarray(start, float) - c
    rad = float(np.linalg.norm(e))
    e /= rad
    u = np.asarray(up, float) / np.linalg.norm(up)
    phi = math.radians(TEARDROP_FLANK_DEG)
    top = math.pi / 2                           # (radial, along up): from the left tangent point round the bottom
    pts2 = [(r * math.cos(t), r * math.sin(t)) for t in np.linspace(top + phi, top - phi + 2 * math.pi, 24)]
    pts2.append((0.0, r / math.cos(phi)))       # the point
    pts = [cq.Vector(*(c + (rad + x) * e + y * u)) for x, y in pts2]
    face = cq.Face.makeFromWires(cq.Wire.makePolygon(pts, close=True))
    return cq.Solid.revolve(face, float(angle_deg), cq.Vector(*c), cq.Vector(*(c + a)))


def polygon_rings(poly):
    """Closed rings (u, v) of a shapely Polygon: the exterior first, then the holes (each ring closed)."""
    rings = [list(poly.exterior.coords)] + [list(i.coords) for i in poly.interiors]
    return [[(float(u), float(v)) for u, v in ring] for ring in rings]


def sheet(poly, y0: float, thickness: float) -> cq.Solid:
    """A planar outline (shapely Polygon in u = X, v = Z) extruded along +Y from y0 by thickness."""
    rings = polygon_rings(poly)
    wires = [cq.Wire.makePolygon([cq.Vector(u, y0, v) for u, v in ring[:-1]], close=True) for ring in rings]
    face = cq.Face.makeFromWires(wires[0], wires[1:])
    return cq.Solid.extrudeLinear(face, cq.Vector(0, thickness, 0))
