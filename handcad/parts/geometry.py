"""CadQuery helpers shared by the part builders: boxes, cylinders, prisms, booleans that keep one solid,
rigid transforms of shapes and the print-bed placement."""
from __future__ import annotations

import cadquery as cq
import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.gp import gp_Trsf

from handcad.core.frames import translate
from handcad.core.tolerances import TOLERANCES


def box(x0, x1, y0, y1, z0, z1) -> cq.Solid:
    """Axis-aligned box from its corner ranges."""
    return cq.Solid.makeBox(x1 - x0, y1 - y0, z1 - z0, cq.Vector(x0, y0, z0))


def cylinder(r, p0, p1) -> cq.Solid:
    """Cylinder of radius r from point p0 to point p1."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    return cq.Solid.makeCylinder(r, float(np.linalg.norm(d)), cq.Vector(*p0), cq.Vector(*d))


def _prism(points, axis: int, a0: float, a1: float) -> cq.Solid:
    """A polygon in the plane normal to coordinate ``axis`` (its two other coordinates, in order), extruded
    along that axis from a0 to a1."""
    i, j = [k for k in range(3) if k != axis]

    def at(p, a):
        v = [0.0, 0.0, 0.0]
        v[i], v[j], v[axis] = p[0], p[1], a
        return cq.Vector(*v)
    wire = cq.Wire.makePolygon([at(p, a0) for p in points], close=True)
    return cq.Solid.extrudeLinear(cq.Face.makeFromWires(wire), at((0.0, 0.0), a1 - a0))


def prism_x(points_yz, x0, x1) -> cq.Solid:
    """A side profile (y, z) polygon extruded along x from x0 to x1."""
    return _prism(points_yz, 0, x0, x1)


def prism_y(points_xz, y0, y1) -> cq.Solid:
    """An (x, z) polygon extruded along y from y0 to y1."""
    return _prism(points_xz, 1, y0, y1)


def prism_z(points_xy, z0, z1) -> cq.Solid:
    """An (x, y) polygon extruded along z from z0 to z1."""
    return _prism(points_xy, 2, z0, z1)


def fuse(*shapes) -> cq.Shape:
    out = shapes[0]
    if len(shapes) > 1:
        out = out.fuse(*shapes[1:]).clean()
    return single_solid(out)


def cut(shape, *tools) -> cq.Shape:
    tools = [t for t in tools if t is not None]
    return single_solid(shape.cut(*tools).clean()) if tools else shape




def single_solid(shape) -> cq.Solid:
    solids = shape.Solids()
    if len(solids) > 1:
        solids = [s for s in solids if s.Volume() > TOLERANCES.sliver_mm3] or solids
    if len(solids) != 1:
        raise RuntimeError(f"expected one solid, got {len(solids)}")
    return solids[0]


def gp_trsf(T) -> gp_Trsf:
    """A rigid 4x4 (rotation re-orthonormalised against round-off) as an OCC gp_Trsf."""
    T = np.asarray(T, dtype=float)
    u, _, vt = np.linalg.svd(T[:3, :3])
    R = u @ vt
    t = gp_Trsf()
    t.SetValues(*(float(v) for v in np.hstack([R, T[:3, 3:]]).ravel()))
    return t


def transform(shape, T) -> cq.Shape:
    """Rigid 4x4 transform of a shape (a copy)."""
    return cq.Shape.cast(BRepBuilderAPI_Transform(shape.wrapped, gp_trsf(T), True).Shape())


def on_bed(shape_world, world2local: np.ndarray, local2bed_rot: np.ndarray) -> np.ndarray:
    """print_transform: world -> a local frame -> a bed rotation, then lifted to z=0 and centred in x, y."""
    T = local2bed_rot @ world2local
    bb = transform(shape_world, T).BoundingBox()
    return translate((-0.5 * (bb.xmin + bb.xmax), -0.5 * (bb.ymin + bb.ymax), -bb.zmin)) @ T


def bounds_of(shape) -> np.ndarray:
    """(2, 3) min and max corners of a shape's bounding box."""
    b = shape.BoundingBox()
    return np.array([[b.xmin, b.ymin, b.zmin], [b.xmax, b.ymax, b.zmax]])


def world_bounds(T, lb) -> np.ndarray:
    """(2, 3) world min/max corners of the local box ``lb`` ((2, 3) min/max) moved by the 4 x 4 ``T``."""
    corners = np.array([[x, y, z, 1.0] for x in lb[:, 0] for y in lb[:, 1] for z in lb[:, 2]])
    w = (T @ corners.T).T[:, :3]
    return np.array([w.min(0), w.max(0)])
