"""The palm's walls against its pockets: thumb bands widened where they would leave a feather edge of wall,
pockets that would end within the printable wall of a face cut through it there (skin tools), and the
islands a pocket cuts off dropped."""
from __future__ import annotations

import math

import cadquery as cq
import numpy as np

from handcad.core.tolerances import TOLERANCES
from handcad.parts import clearance as cl
from handcad.parts.geometry import bounds_of
from handcad.parts.palm.layout import boxes_overlap


def band_radii(bands, azimuth_deg) -> list[float]:
    """Outer radii, ascending, of the thumb bands (see clearance.thumb_bands) whose span covers the azimuth."""
    out = []
    for polys, start, span in bands:
        if span >= 360.0 or (azimuth_deg - start) % 360.0 <= span:
            out.append(float(max(np.max(P[:, 0]) for P in polys)))
    return sorted(out)


def wall_planes(boxes) -> list[tuple[np.ndarray, float]]:
    """Vertical wall faces of hollow boxes [(footprint [[x0, y0, ..], [x1, y1, ..]], wall)] as
    (outward normal n (x, y), offset d): the face is n . p = d, the wall's material on n . p < d."""
    out = []
    for b, w in boxes:
        for k in (0, 1):
            e = np.eye(2)[k]
            out += [(-e, -b[0, k]), (e, b[0, k] + w), (-e, -(b[1, k] - w)), (e, b[1, k])]
    return out


FEATHER_STEP_DEG = 0.1     # widening step of a thumb band's end (search)
FEATHER_MAX_DEG = 30.0     # widening given up beyond this (the band is left as it is)


def clear_walls(bands, planes, min_angle_deg):
    """Thumb bands (see clearance.thumb_bands) with each end widened where it would cross a wall face
    within the band's radii at less than ``min_angle_deg`` (a feather edge of wall beside the pocket):
    the end turns outwards until the crossing lies past the band's radii (the wall there is all pocket,
    or ends on the band's round face, square to it)."""
    out = []
    for polys, start, span in bands:
        if span >= 360.0:
            out.append((polys, start, span))
            continue
        r = np.concatenate([P[:, 0] for P in polys])
        r0, r1 = float(r.min()), float(r.max())
        ends = {-1: 0.0, 1: 0.0}                     # widening at the start (-1) and the end (+1) side, deg
        for side in (-1, 1):
            delta = 0.0
            while delta <= FEATHER_MAX_DEG and feathers(start + (span if side > 0 else 0.0) + side * delta,
                                                         side, planes, r0, r1, min_angle_deg):
                delta += FEATHER_STEP_DEG
            ends[side] = delta if delta <= FEATHER_MAX_DEG else 0.0
        span2 = min(360.0, span + ends[-1] + ends[1])
        out.append((polys, start - ends[-1], span2))
    return out


def feathers(psi_deg, side, planes, r0, r1, min_angle_deg) -> bool:
    """Does a band end at azimuth psi (the pocket on the ``-side`` of it) cross a wall face at radius
    r0 < r < r1 leaving wall material in a wedge sharper than min_angle_deg?"""
    a = math.radians(psi_deg)
    e = np.array([math.cos(a), math.sin(a)])
    m = -side * np.array([-math.sin(a), math.cos(a)])   # towards the pocket, normal to the end
    for n, d in planes:
        ne = float(n @ e)
        if abs(ne) < 1e-12:
            continue
        rc = d / ne
        if not r0 < rc < r1:
            continue
        wedge = math.pi - math.acos(max(-1.0, min(1.0, float(n @ m))))
        if wedge < math.radians(min_angle_deg):
            return True
    return False


def wall_slabs(boxes) -> list[tuple[int, np.ndarray, tuple[float, float]]]:
    """Vertical walls of hollow boxes [(bounds [[x0, y0, z0], [x1, y1, z1]], wall[, (below, above)])] as (normal
    axis k, slab bounds, z overrun): the wall's material between its outer and inner face along axis k, and how
    far a column through it runs on below and above the slab (where the slab ends at the piece's own bottom or
    top face: a column ending exactly on that face would leave a line of zero-thickness wall there)."""
    out = []
    for b, w, *over in boxes:
        for k in (0, 1):
            for lo, hi in ((b[0, k], b[0, k] + w), (b[1, k] - w, b[1, k])):
                s = np.array(b, float)
                s[0, k], s[1, k] = lo, hi
                out.append((k, s, tuple(over[0]) if over else (0.0, 0.0)))
    return out


def skin_tools(tools, slabs, skin):
    """The rule "a pocket tool never ends within ``skin`` of a wall face it does not cut through": for each
    wall slab (see wall_slabs) and each of its two faces, the columns (along the wall normal) where a tool
    reaches within ``skin`` of the face without crossing it are cut through the whole wall. Returns the
    extra cutting tools (prisms across the slabs); a tool that stays ``skin`` short of a face, or crosses
    it, adds nothing there."""
    import manifold3d

    from handcad.core import mesh as hm
    from handcad.parts.tessellate import tessellate

    mans = []
    for t in tools:
        m = hm.to_manifold(tessellate(t, TOLERANCES.skin_tess_mm))
        if m.status() == manifold3d.Error.NoError and not m.is_empty():
            mans.append((m, bounds_of(t)))
    out = []
    for k, s, over in slabs:
        u, v = [i for i in range(3) if i != k]
        perm = np.zeros((3, 4))
        perm[0, u], perm[1, v], perm[2, k] = 1.0, 1.0, 1.0        # (u, v, k): project along the wall normal
        cols = []
        for m, tb in mans:
            if boxes_overlap(tb, s, skin):
                cols += _near_face_columns(m, k, s, skin, perm)
        if cols:
            out += _column_prisms(cols, k, s, u, v, over)
    return out


def _column_overrun(cs, s, u, v, over):
    """The parts of column ``cs`` that reach within a hair of the slab's bottom or top, carried on ``over`` past
    it (an empty section where nothing reaches)."""
    import manifold3d
    zi = 0 if u == 2 else 1                 # which cross-section coordinate is z
    out = manifold3d.CrossSection()
    for end, sign, d in ((s[0, 2], -1.0, over[0]), (s[1, 2], 1.0, over[1])):
        if d <= 0.0:
            continue
        band = np.array([[s[0, u], s[0, v]], [s[1, u], s[1, v]]], float)
        band[0, zi], band[1, zi] = (end - TOLERANCES.skin_sheet_mm, end) if sign > 0 else (end, end + TOLERANCES.skin_sheet_mm)
        edge = cs ^ manifold3d.CrossSection.square(tuple(band[1] - band[0])).translate(tuple(band[0]))
        if edge.is_empty():
            continue
        step = [0.0, 0.0]
        step[zi] = sign * d
        # the edge strip swept out past the end: the hull of it and its shifted copy, piece by piece
        for piece in edge.decompose():
            out = out + (piece + piece.translate(tuple(step))).hull()
    return out


def _mbox(lo, hi):
    """A manifold3d box from its corners."""
    import manifold3d
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return manifold3d.Manifold.cube(tuple(float(v) for v in hi - lo)).translate(tuple(float(v) for v in lo))


def _near_face_columns(m, k, s, skin, perm) -> list:
    """The cross-sections (projected along the wall normal k by ``perm``) where tool ``m`` reaches within
    ``skin`` of a face of slab ``s`` without cutting through that face."""
    cols = []
    for face, inward in ((s[0, k], 1.0), (s[1, k], -1.0)):
        zone, sheet = s.copy(), s.copy()
        zone[0 if inward > 0 else 1, k] = face
        zone[1 if inward > 0 else 0, k] = face + inward * skin
        sheet[0 if inward > 0 else 1, k] = face - inward * TOLERANCES.skin_sheet_mm
        sheet[1 if inward > 0 else 0, k] = face
        near = m ^ _mbox(zone.min(0), zone.max(0))
        if near.is_empty():
            continue
        cs = near.transform(perm).project()
        through = m ^ _mbox(sheet.min(0), sheet.max(0))
        if not through.is_empty():
            cs = cs - through.transform(perm).project()
        if not cs.is_empty():
            cols.append(cs)
    return cols


def _column_prisms(cols, k, s, u, v, over=(0.0, 0.0)) -> list:
    """The columns (cross-sections in the slab's (u, v) plane) as CadQuery prisms through the whole slab; a
    column reaching the slab's bottom or top runs on by ``over`` (below, above) past it."""
    import manifold3d
    out = []
    lo, hi = s[0].copy(), s[1].copy()
    lo[2], hi[2] = lo[2] - over[0], hi[2] + over[1]
    cols = [c + _column_overrun(c, s, u, v, over) for c in cols]
    rect = manifold3d.CrossSection.square((hi[u] - lo[u], hi[v] - lo[v])).translate((lo[u], lo[v]))
    cs = manifold3d.CrossSection.batch_boolean(cols, manifold3d.OpType.Add)
    cs = (cs.offset(TOLERANCES.skin_sheet_mm, manifold3d.JoinType.Miter) ^ rect).simplify(0.005)
    for P in cs.to_polygons():
        P = np.asarray(P, float)
        if cl._signed_area(P) < 1e-4:     # a hole contour: its outline's prism cuts it anyway
            continue
        pts = []
        for a, b in P:
            q = np.zeros(3)
            q[u], q[v], q[k] = a, b, s[0, k]
            pts.append(cq.Vector(*q))
        wire = cq.Wire.makePolygon(pts, close=True)
        d = np.zeros(3)
        d[k] = s[1, k] - s[0, k]
        out.append(cq.Solid.extrudeLinear(cq.Face.makeFromWires(wire), cq.Vector(*d)))
    return out


def pocket(shape, tools):
    """Cut the swept-region tools; pieces they cut off (islands inside a finger's or the thumb's
    sweep) are dropped. Returns (solid, dropped volume mm3)."""
    solids = sorted(shape.cut(*tools).clean().Solids(), key=lambda s: -s.Volume())
    return solids[0], float(sum(s.Volume() for s in solids[1:]))


SKIN_SIMPLIFY_MM = 0.02     # the thin region's outline, simplified (fewer, longer prism faces)


def plate_skin_tools(shape, z0: float, z1: float, skin: float, margin: float = 0.05) -> list:
    """The rule "a pocket never leaves a horizontal plate thinner than ``skin``" for the plate of ``shape``
    between z0 and z1: where a face has material and the plane ``skin`` further in has none (the feather edge
    of a swept region leaving the plate at a shallow angle, or a floor thinner than skin), a prism through the
    plate, ``margin`` wider, cuts it away. What is left at a prism's side is at least ``skin`` thick."""
    import manifold3d

    from handcad.core import mesh as hm
    from handcad.parts.tessellate import tessellate

    man = hm.to_manifold(tessellate(shape, TOLERANCES.skin_tess_mm))
    eps = 1e-3
    thin = ((man.slice(z1 - eps) - man.slice(z1 - skin)) + (man.slice(z0 + eps) - man.slice(z0 + skin)))
    noise = 0.01           # tessellation differences between two sections of one vertical face
    thin = thin.offset(-noise, manifold3d.JoinType.Miter).offset(noise + margin, manifold3d.JoinType.Miter)
    thin = thin.simplify(SKIN_SIMPLIFY_MM)
    if thin.is_empty():
        return []
    return [_prism(piece, z0 - 1.0, z1 + 1.0) for piece in thin.decompose()]


def skin_cut(plate, z0: float, z1: float, skin: float, island_max: float):
    """The plate with :func:`plate_skin_tools` cut away, and the volume of the pieces that cut drops (mm3); the
    plate as it was, (plate, 0.0), when the cut would drop more than ``island_max`` (it would cut the plate
    apart: the thin wall stays and the wall check refuses it)."""
    tools = plate_skin_tools(plate, z0, z1, skin)
    if not tools:
        return plate, 0.0
    fixed, dropped = pocket(plate, tools)
    if dropped > island_max or not _meshes_closed(fixed):
        return plate, 0.0
    return fixed, dropped


def _meshes_closed(shape) -> bool:
    """Does the shape tessellate (at the export's tolerance) into one closed manifold? A cut whose faces run
    nearly along the plate's own can leave faces the mesher does not close."""
    import manifold3d

    from handcad.core import mesh as hm
    from handcad.parts.tessellate import tessellate
    return hm.to_manifold(tessellate(shape)).status() == manifold3d.Error.NoError


def _prism(section, z0: float, z1: float):
    """A vertical CadQuery prism from z0 to z1 of a manifold3d CrossSection of one outline and its holes."""
    rings = [np.asarray(r, float) for r in section.to_polygons()]
    area = lambda r: 0.5 * float(np.sum(r[:, 0] * np.roll(r[:, 1], -1) - np.roll(r[:, 0], -1) * r[:, 1]))
    rings.sort(key=lambda r: -abs(area(r)))
    wires = [cq.Wire.makePolygon([cq.Vector(float(x), float(y), z0) for x, y in r], close=True) for r in rings]
    face = cq.Face.makeFromWires(wires[0], wires[1:])
    return cq.Solid.extrudeLinear(face, cq.Vector(0.0, 0.0, z1 - z0))
