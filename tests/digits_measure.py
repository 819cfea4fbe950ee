"""Measuring the digits v2 on their built solids (tests only): meshes, solid runs along a line by ray casting,
and a screw's stack (engagement, tip clearance, floor, head wall) from its fastening record."""
from __future__ import annotations

import math

import manifold3d
import numpy as np

from handcad.parts.tessellate import tessellate

REACH = 40.0     # how far along a screw's axis the rays look, mm


def manifold(shape, tol=0.02):
    m = tessellate(shape, tol, 0.1)
    return manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(m.vertices, np.float32),
                                               tri_verts=np.asarray(m.faces, np.uint32)))


def solid_runs(man, p0, d, reach=REACH):
    """[(s_in, s_out)] where the line p0 + s d (s in [-reach, reach]) is inside the solid."""
    p0, d = np.asarray(p0, float), np.asarray(d, float) / np.linalg.norm(d)
    a, b = p0 - reach * d, p0 + reach * d
    hits = man.ray_cast(tuple(a), tuple(b))
    s = sorted((h.distance * 2 * reach - reach, float(np.dot(h.normal, d))) for h in hits)
    runs, start = [], None
    for si, nd in s:
        if nd < 0 and start is None:          # entering (the face normal points against the ray)
            start = si
        elif nd > 0 and start is not None:
            runs.append((start, si))
            start = None
    return runs


def _perp(d):
    d = np.asarray(d, float) / np.linalg.norm(d)
    e = np.cross(d, [1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.cross(d, [0.0, 1.0, 0.0])
    e /= np.linalg.norm(e)
    return e, np.cross(d, e)


def ring(seat, axis, r, n=8):
    e1, e2 = _perp(axis)
    return [np.asarray(seat, float) + r * (math.cos(t) * e1 + math.sin(t) * e2) for t in np.linspace(0, 2 * math.pi, n, endpoint=False)]


def measure_screw(rec, mans: dict) -> dict:
    """A screw's stack measured on the solids ``mans`` {part name: Manifold} (s along the axis from the seat):
    engagement = solid of the 'into' part at the thread's radius between its entry and the tip (the least of
    the 6 of 8 rays clear of a teardrop pilot's point: the thread cuts only the round part); tip clearance = from the tip to where the axis ray enters the 'into' part (the pilot's bottom);
    floor = that part's material beyond; head wall = the first clearance part's solid under the head's
    bearing ring (the median of 8 rays: a teardrop clearance hole's point interrupts one or two)."""
    s = rec["screw"]
    seat, ax, L = np.asarray(s["seat"]), np.asarray(s["axis"]), s["length_mm"]
    into = mans[s["into"]]
    eng = []
    for p in ring(seat, ax, s["d_mm"] / 2 * 0.98):
        runs = [(max(a, 0.0), min(b, L)) for a, b in solid_runs(into, p, ax) if b > 0 and a < L]
        eng.append(sum(b - a for a, b in runs if b > a))
    axis_runs = [(a, b) for a, b in solid_runs(into, seat, ax) if b > L - 1e-6]
    if axis_runs:
        a, b = axis_runs[0]
        tip_clr, floor = a - L, b - a
    else:
        tip_clr, floor = math.inf, 0.0
    head = []
    first = mans[s["clearance"][0]]
    r_b = 0.5 * (s["clear_d_mm"] / 2 + s["head_d_mm"] / 2)
    for p in ring(seat, ax, r_b):
        runs = [(a, b) for a, b in solid_runs(first, p, ax) if b > 1e-6]
        head.append(runs[0][1] - max(runs[0][0], 0.0) if runs and runs[0][0] < 0.05 else 0.0)
    return {"engagement": float(np.sort(eng)[2]), "tip_clearance": tip_clr, "floor": floor, "head_wall": float(np.median(head))}


def tendon_polyline(seg):
    """The tendon segment's centre line (world) as the checks follow it (handcad.check.cable.path): a guide sits at
    the corner of the path's polyline, the cable's centre line on an arc of the guide's radius + cable_d / 2
    inscribed there (a guide at the segment's first point, its mouth, has no corner)."""
    from handcad.check.cable import path
    pts = [np.asarray(p["p"], float) for p in seg["points"]]
    radii = [None if p.get("guide") is None else p["guide"]["radius_mm"] + seg["cable_d_mm"] / 2 for p in seg["points"]]
    return list(path(pts, radii)[0])


def path_overlap(points, mans, r=0.2):
    """Volume of a thin tube (radius r) along the points inside the solids ``mans``: ~0 when the cable's path is clear."""
    from handcad.core.mesh import segment_manifold
    tube = None
    for a, b in zip(points[:-1], points[1:]):
        if np.linalg.norm(b - a) < 1e-6:
            continue
        s = segment_manifold(a, b, r)
        tube = s if tube is None else tube + s
    return sum((tube ^ m).volume() for m in mans)


def assert_printable_walls(parts: dict) -> None:
    """Every PLA and TPU part's thinnest wall (handcad.check's wall_thickness) is at least its printable minimum."""
    from handcad.check.limits import Limits
    from handcad.check.model import PartGeom
    from handcad.check.part import wall_thickness
    for p in parts.values():
        if p.material in ("pla", "tpu"):
            g = PartGeom(p.name, p.family, p.material, 1, p.body, p.print_transform, p.meta,
                         mesh_world=tessellate(p.shape, 0.02, 0.25))
            t, where, limit = wall_thickness(g, Limits())
            assert t >= limit - 0.02, (p.name, t, where)
