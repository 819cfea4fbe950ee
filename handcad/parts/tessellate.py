"""Meshing a CadQuery shape (the OCP kernel): a merged triangle mesh at explicit tolerances.

:func:`tessellate` meshes a CadQuery shape at an explicit *absolute*
deflection (mm) and angular deflection (rad) from a fresh copy, so the
triangulation cached on the caller's shape (CadQuery meshes with a
*relative* tolerance and keeps the result) never leaks into an STL.
"""
from __future__ import annotations

import numpy as np

from handcad.core.tolerances import TOLERANCES


def tessellate(shape, tolerance: float = TOLERANCES.mesh_mm, angular_tolerance: float = TOLERANCES.mesh_angular_rad):
    """A merged ``trimesh.Trimesh`` of a CadQuery shape (or OCP ``TopoDS_Shape``), mm.

    Meshes a copy whose old triangulation is cleared, sequentially (no
    parallel meshing, so the result is reproducible), with ``tolerance``
    an absolute deflection in the shape's units.
    """
    import trimesh
    from OCP.BRep import BRep_Tool
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    if not (tolerance > 0 and angular_tolerance > 0):
        raise ValueError("tolerance and angular_tolerance must be positive")
    wrapped = getattr(shape, "wrapped", shape)
    copy = BRepBuilderAPI_Copy(wrapped, True, False).Shape()
    BRepTools.Clean_s(copy)
    BRepMesh_IncrementalMesh(copy, float(tolerance), False, float(angular_tolerance), False)

    verts, tris, offset = [], [], 0
    exp = TopExp_Explorer(copy, TopAbs_FACE)
    while exp.More():
        face = TopoDS.Face_s(exp.Current())
        loc = TopLoc_Location()
        poly = BRep_Tool.Triangulation_s(face, loc)
        exp.Next()
        if poly is None:
            continue
        trsf = loc.Transformation()
        n = poly.NbNodes()
        pts = np.empty((n, 3))
        for i in range(n):
            p = poly.Node(i + 1).Transformed(trsf)
            pts[i] = (p.X(), p.Y(), p.Z())
        t = np.empty((poly.NbTriangles(), 3), dtype=np.int64)
        for i in range(t.shape[0]):
            a, b, c = poly.Triangle(i + 1).Get()
            t[i] = (a, b, c)
        t -= 1
        if face.Orientation() == TopAbs_REVERSED:
            t = t[:, [0, 2, 1]]
        verts.append(pts)
        tris.append(t + offset)
        offset += n
    if not verts:
        raise ValueError("the shape has no faces to mesh")
    mesh = trimesh.Trimesh(np.vstack(verts), np.vstack(tris), process=True)
    mesh.merge_vertices()
    # a cone's apex (a degenerate edge of the BRep) is meshed with a triangle that repeats a vertex: its edge
    # to itself is seen once, so the mesh would not be closed. Dropping such a triangle changes no other
    # edge's count (its two other edges are one edge, seen once each way)
    f = mesh.faces
    mesh.update_faces(~((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])))
    mesh.remove_unreferenced_vertices()
    return mesh
