"""handcad.parts.palm.walls.plate_skin_tools: a swept region that leaves a horizontal plate at a shallow angle
leaves a feather edge (the teen profile's lid did: 0.19 mm); the plate is cut through there instead."""
import numpy as np
import pytest

pytest.importorskip("cadquery")

from handcad.check.limits import Limits  # noqa: E402
from handcad.check.model import PartGeom  # noqa: E402
from handcad.check.part import wall_thickness  # noqa: E402
from handcad.parts.geometry import box, cut, cylinder  # noqa: E402
from handcad.parts.palm.walls import plate_skin_tools, skin_cut  # noqa: E402
from handcad.parts.tessellate import tessellate  # noqa: E402

SKIN = 0.9


def _wall(shape) -> float:
    g = PartGeom("plate", "palm", "pla", 1, "palm", np.eye(4), {}, mesh_world=tessellate(shape, 0.02, 0.25))
    t, _, _ = wall_thickness(g, Limits())
    return t


def _grazed_plate(y0=5.0, y1=15.0):
    """A 40 x 20 x 3 mm plate whose underside a 60 mm cylinder (axis along y, from y0 to y1) cuts up to 0.2 mm
    below the top."""
    plate = box(0, 40, 0, 20, 0, 3)
    r = 60.0
    return cut(plate, cylinder(r, (20, y0, 2.8 - r), (20, y1, 2.8 - r)))


def test_a_grazing_pocket_leaves_a_feather_edge():      # the broken input: the wall check sees it
    assert _wall(_grazed_plate()) < 0.8


def test_the_plate_is_cut_through_where_it_would_be_thinner_than_the_skin():
    plate = _grazed_plate()
    fixed, dropped = skin_cut(plate, 0.0, 3.0, SKIN, island_max=5.0)
    assert _wall(fixed) >= 0.8 - 1e-3
    assert dropped == 0.0 and fixed.Volume() < plate.Volume() - 1.0      # a hole through the thin middle


def test_a_cut_that_would_cut_the_plate_apart_is_not_made():
    plate = _grazed_plate(-1.0, 21.0)          # the thin band runs across the whole plate
    fixed, dropped = skin_cut(plate, 0.0, 3.0, SKIN, island_max=5.0)
    assert fixed is plate and dropped == 0.0   # left thin: the wall check refuses it
    assert _wall(fixed) < 0.8


def test_a_plate_without_thin_parts_is_left_alone():
    plate = cut(box(0, 40, 0, 20, 0, 3), cylinder(2.0, (10, 10, -1), (10, 10, 4)))    # a through hole
    assert plate_skin_tools(plate, 0.0, 3.0, SKIN) == []


def _wall_with_a_pocket_tip_at_the_top(over):
    """A wall 20 x 3 x 10 mm (y 0..3) and a pocket from its inner side that stops 0.2 mm short of its outer face
    y = 0, a triangle (in x, z) whose tip is on the wall's top: skin_tools cuts the column through the wall."""
    import cadquery as cq

    from handcad.parts.palm.walls import skin_tools, wall_slabs
    tri = cq.Wire.makePolygon([cq.Vector(-2, 0.2, 6), cq.Vector(2, 0.2, 6), cq.Vector(0, 0.2, 10)], close=True)
    tool = cq.Solid.extrudeLinear(cq.Face.makeFromWires(tri), cq.Vector(0, 10, 0))
    wall = box(-10, 10, 0, 3, 0, 10)
    slabs = [s for s in wall_slabs([(np.array([[-10, 0, 0], [10, 20, 10]]), 3.0, over)]) if s[0] == 1][:1]
    cols = skin_tools([tool], slabs, SKIN)
    return cut(wall, tool, *cols), cols


def test_without_an_overrun_a_skin_column_ends_on_the_top_face():
    """Where two such columns and a pocket's opening meet on the top face, the wall between them pinches to a
    line (palm_lower of the 120 x 60 mm hand: two open or over-shared edges, see test_range_builds)."""
    piece, cols = _wall_with_a_pocket_tip_at_the_top((0.0, 0.0))
    assert cols and max(c.BoundingBox().zmax for c in cols) == pytest.approx(10.0, abs=1e-6)


def test_a_skin_column_reaching_the_top_face_runs_on_through_it():
    piece, cols = _wall_with_a_pocket_tip_at_the_top((1.0, 1.0))
    assert max(c.BoundingBox().zmax for c in cols) == pytest.approx(11.0, abs=1e-6)
    assert min(c.BoundingBox().zmin for c in cols) > 5.0          # nothing reaches the bottom: no overrun there
    mesh = tessellate(piece)
    assert mesh.is_watertight and len(piece.Solids()) == 1
