"""Collision pieces and inertials of the simulated bodies, from the part set's own meshes (world mm, open pose).

Every piece is convex (MuJoCo collides a mesh as its convex hull): a finger or thumb shell half is its
hull; a part the record splits (``convex_split`` in the meta: the thumb's bent link) is cut there and each
side hulled; the palm (hollow, with pockets) is cut into cubes of ``PALM_CELL_MM`` and each piece hulled,
which keeps its faces and concavities at that scale. Flexure strips, PET inserts, servos, mounts and
pulleys carry mass (the inertials) but no collision geometry: they bend with the links or sit inside the palm.
"""
from __future__ import annotations

import numpy as np

from handcad.core.catalogue import material

PALM_CELL_MM = 25.0
COLLIDING_FAMILIES = ("palm", "finger_shell", "thumb", "pad", "finger_pad")
MIRROR = np.diag([-1.0, 1.0, 1.0])


def _hull(mesh):
    h = mesh.convex_hull
    return h if h.volume > 1e-3 else None


def _split(mesh, planes):
    """Pieces of a mesh on each side of the recorded split planes [(point, normal), ...] (manifold3d's
    split_by_plane: trimesh's capped slice needs networkx)."""
    from handcad.core.mesh import from_manifold, to_manifold
    pieces = [to_manifold(mesh)]
    for point, normal in planes:
        n = np.asarray(normal, float) / np.linalg.norm(normal)
        offset = float(n @ np.asarray(point, float))
        pieces = [h for m in pieces for h in m.split_by_plane(tuple(float(v) for v in n), offset) if not h.is_empty()]
    return [from_manifold(m) for m in pieces]


def _palm_cells(mesh, cell=PALM_CELL_MM):
    import manifold3d
    import trimesh
    from handcad.core.mesh import from_manifold, to_manifold
    man = to_manifold(mesh)
    lo, hi = mesh.bounds
    out = []
    edges = [np.arange(lo[k], hi[k] + cell, cell) for k in range(3)]
    for x in edges[0][:-1]:
        for y in edges[1][:-1]:
            for z in edges[2][:-1]:
                box = manifold3d.Manifold.cube([cell, cell, cell]).translate([float(x), float(y), float(z)])
                piece = man ^ box
                if piece.volume() < 1.0:
                    continue
                m = from_manifold(piece)
                for comp in m.split(only_watertight=False) if hasattr(m, "split") else [m]:
                    if isinstance(comp, trimesh.Trimesh) and comp.volume > 1.0:
                        out.append(comp)
    return out


def collision_pieces(model) -> dict:
    """body -> [convex trimesh pieces, world mm] from a :class:`handcad.check.model.Model`."""
    out = {}
    for g in model.parts.values():
        if g.mesh_world is None or g.family not in COLLIDING_FAMILIES:
            continue
        if g.family == "palm":
            raw = _palm_cells(g.mesh_world)
        elif g.meta.get("convex_split"):
            raw = _split(g.mesh_world, g.meta["convex_split"])
        else:
            raw = [g.mesh_world]
        out.setdefault(g.body, []).extend(h for h in (_hull(m) for m in raw) if h is not None)
    return out


def body_inertials(model) -> dict:
    """body -> (mass g, centre of mass mm, inertia g mm^2 about it, world axes) of every part on it."""
    acc = {}
    for g in model.parts.values():
        if g.mesh_world is None or g.material not in ("pla", "tpu", "pet") or g.body == "palm":
            continue
        rho = float(material(g.material)["density_g_cm3"]) * 1e-3          # g/mm^3
        m = g.mesh_world
        mass = abs(float(m.volume)) * rho * int(g.quantity)
        if mass <= 0:
            continue
        com = np.asarray(m.center_mass if m.is_volume else m.bounds.mean(axis=0), float)
        inertia = np.asarray(m.moment_inertia, float) * rho if m.is_volume else np.eye(3) * mass * 10.0
        acc.setdefault(g.body, []).append((mass, com, inertia))
    out = {}
    for body, items in acc.items():
        M = sum(i[0] for i in items)
        c = sum(i[0] * i[1] for i in items) / M
        I = np.zeros((3, 3))
        for mass, com, inertia in items:
            d = com - c
            I += inertia + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
        out[body] = (M, c, I)
    return out


def mirrored(mesh):
    """The mesh mirrored x -> -x (a left hand), faces turned to keep the outward normals."""
    m = mesh.copy()
    m.vertices = np.asarray(m.vertices) @ MIRROR
    m.invert()
    return m
