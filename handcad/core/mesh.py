"""Triangle meshes of parts, without the CAD kernel: deterministic binary STL, canonical hashes, manifolds.

(Meshing a CadQuery shape is :func:`handcad.parts.tessellate.tessellate`.)

* :func:`stl_bytes` / :func:`write_stl` write binary STL byte for byte the
  same for the same mesh: an all-zero 80-byte header, float32 records.
* :func:`mesh_hash` is a canonical SHA-256 of a mesh that does not depend on
  vertex or triangle order (vertices rounded to :data:`HASH_DECIMALS`).
* :func:`to_manifold` turns a mesh into a ``manifold3d.Manifold`` after
  merging vertices (an STL stores every triangle's corners apart: without
  the merge manifold3d reports NotManifold).
"""
from __future__ import annotations

import hashlib
import struct
from pathlib import Path

import numpy as np

HASH_DECIMALS = 4              # vertex rounding of mesh_hash, mm
STL_HEADER = bytes(80)

_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def transformed(mesh, matrix):
    """A copy of ``mesh`` moved by a 4x4 matrix (the original is left alone)."""
    m = mesh.copy()
    m.apply_transform(np.asarray(matrix, dtype=float))
    return m


def stl_bytes(mesh) -> bytes:
    """Binary STL of a mesh: zero header, triangle count, float32 normal + corners, zero attribute."""
    v = np.asarray(mesh.vertices, dtype=np.float64)[np.asarray(mesh.faces)]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, ln, out=np.zeros_like(n), where=ln > 0)
    rec = np.zeros(len(v), dtype=_STL_RECORD)
    rec["normal"] = n
    rec["v"] = v
    return STL_HEADER + struct.pack("<I", len(v)) + rec.tobytes()


def write_stl(path: Path, mesh) -> None:
    Path(path).write_bytes(stl_bytes(mesh))


def read_stl(path: Path):
    """A binary STL as a merged ``trimesh.Trimesh`` (vertices float64 from the file's float32)."""
    import trimesh

    data = Path(path).read_bytes()
    if len(data) < 84:
        raise ValueError(f"{path}: not a binary STL (only {len(data)} bytes)")
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * count:
        raise ValueError(f"{path}: not a binary STL ({len(data)} bytes for {count} triangles)")
    rec = np.frombuffer(data, dtype=_STL_RECORD, count=count, offset=84)
    v = rec["v"].astype(np.float64).reshape(-1, 3)
    mesh = trimesh.Trimesh(v, np.arange(len(v)).reshape(-1, 3), process=True)
    mesh.merge_vertices()
    return mesh


def mesh_hash(mesh, decimals: int = HASH_DECIMALS) -> str:
    """SHA-256 of a mesh's triangles, independent of vertex and triangle order.

    Corners are rounded to ``decimals``; each triangle is rotated (keeping
    its orientation) to start at its smallest corner; triangles are sorted.
    """
    v = np.round(np.asarray(mesh.vertices, dtype=np.float64), decimals) + 0.0   # no -0.0
    tri = v[np.asarray(mesh.faces)]                                               # (n, 3, 3)
    # rank of every corner in lexicographic (x, y, z) order, then each triangle's smallest corner
    corners = tri.reshape(-1, 3)
    rank = np.argsort(np.lexsort((corners[:, 2], corners[:, 1], corners[:, 0]))).reshape(-1, 3)
    first = np.argmin(rank, axis=1)
    idx = (first[:, None] + np.arange(3)[None, :]) % 3
    rot = np.take_along_axis(tri, idx[:, :, None], axis=1).reshape(-1, 9)
    rot = rot[np.lexsort(rot.T[::-1])]
    return hashlib.sha256(np.ascontiguousarray(rot, dtype="<f8").tobytes()).hexdigest()


def to_manifold(mesh):
    """``manifold3d.Manifold`` of a mesh, vertices merged first; check ``.status()`` for errors."""
    import manifold3d

    m = mesh.copy()
    m.merge_vertices()
    mm = manifold3d.Mesh(vert_properties=np.ascontiguousarray(m.vertices, dtype=np.float32),
                         tri_verts=np.ascontiguousarray(m.faces, dtype=np.uint32))
    return manifold3d.Manifold(mm)


def from_manifold(man):
    """A ``trimesh.Trimesh`` of a manifold."""
    import trimesh

    mm = man.to_mesh()
    return trimesh.Trimesh(np.asarray(mm.vert_properties)[:, :3].astype(np.float64),
                           np.asarray(mm.tri_verts, dtype=np.int64), process=False)


WALL_ANTIPARALLEL_DEG = 20.0     # a wall's far face is within this of antiparallel; else it is an edge
WALL_SAMPLES_PER_MM2 = 0.5       # the wall check's surface samples ...
WALL_SAMPLES_MIN, WALL_SAMPLES_MAX = 300, 4000      # ... at least and at most


def wall_sample_count(area: float, per_mm2: float = WALL_SAMPLES_PER_MM2, lo: int = WALL_SAMPLES_MIN,
                      hi: int = WALL_SAMPLES_MAX) -> int:
    """How many surface samples the wall check takes on a mesh of this area (mm2)."""
    return int(np.clip(area * per_mm2, lo, hi))


def wall_probes(mesh, man, n: int, probe: float, antiparallel_deg: float = WALL_ANTIPARALLEL_DEG, seed: int = 0):
    """(points, normals, thickness) of the walls at ``n`` surface samples (seeded): each sample casts a ray
    inward (against its face normal) up to ``probe``; the first hit is the opposite face. A sample counts
    only where that face is within ``antiparallel_deg`` of antiparallel (near a sharp edge the ray meets the
    edge's other face at any small distance: an edge, not a thin wall). ``man`` is the mesh's manifold."""
    import math

    import trimesh
    pts, fi = trimesh.sample.sample_surface(mesh, n, seed=seed)
    normals = mesh.face_normals[fi]
    eps = 1e-4
    cos_wall = math.cos(math.radians(antiparallel_deg))
    keep, ts = [], []
    for i, (p, nv) in enumerate(zip(pts, normals)):
        hits = man.ray_cast(tuple(p - eps * nv), tuple(p - probe * nv))
        if not hits or float(np.dot(nv, hits[0].normal)) > -cos_wall:
            continue
        keep.append(i)
        ts.append(eps + hits[0].distance * (probe - eps))
    return pts[keep], normals[keep], np.asarray(ts, dtype=float)


def segment_manifold(p0, p1, r, segments: int = 24):
    """A manifold3d cylinder of radius r from point p0 to point p1 (flat ends)."""
    import manifold3d
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    v = p1 - p0
    length = float(np.linalg.norm(v))
    z = v / length
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    T = np.column_stack([x, np.cross(z, x), z, p0])
    return manifold3d.Manifold.cylinder(length, r, r, segments).transform(T.tolist())


def matrix3x4(T) -> np.ndarray:
    """The 3x4 affine part of a 4x4 matrix, as manifold3d's ``transform`` wants it."""
    return np.ascontiguousarray(np.asarray(T, dtype=np.float64)[:3, :4])
