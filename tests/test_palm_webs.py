"""handcad.parts.palm.webs.cut_thin_webs: two pockets that meet at a shallow angle or nearly touch leave a web
of wall thinner than the printable skin between them (a 0.01 mm fin beside the thumb's band in the 200 x 90 mm
hand's palm_lower, 0.1 mm in the 160 x 64 mm hand's lid); it is cut away, and a piece without one is left alone."""
import numpy as np
import pytest

pytest.importorskip("cadquery")

from handcad.check.limits import Limits  # noqa: E402
from handcad.check.model import PartGeom  # noqa: E402
from handcad.check.part import wall_thickness  # noqa: E402
from handcad.parts.geometry import box, cut  # noqa: E402
from handcad.parts.palm.webs import cut_thin_webs  # noqa: E402
from handcad.parts.tessellate import tessellate  # noqa: E402

LIMIT, SKIN = 0.8, 0.9


def _wall(shape) -> float:
    g = PartGeom("piece", "palm", "pla", 1, "palm", np.eye(4), {}, mesh_world=tessellate(shape))
    return wall_thickness(g, Limits())[0]


def _finned(gap=0.3):
    """A 20 x 10 x 10 mm block with two pockets from the top, ``gap`` apart: a fin between them, on the floor."""
    a, b = 10.0 - gap / 2, 10.0 + gap / 2
    return cut(box(0, 20, 0, 10, 0, 10), box(2, a, -1, 11, 3, 11), box(b, 18, -1, 11, 3, 11))


def test_two_pockets_close_together_leave_a_thin_fin():       # the broken input: the wall check sees it
    assert _wall(_finned()) < LIMIT


def test_the_fin_is_cut_away():
    piece = _finned()
    fixed, rec = cut_thin_webs(piece, LIMIT, SKIN, island_max=5.0)
    assert rec["cuts"] >= 1 and rec["removed_mm3"] == pytest.approx(0.3 * 10 * 7, rel=0.15)
    assert _wall(fixed) >= LIMIT
    assert len(fixed.Solids()) == 1 and tessellate(fixed).is_watertight
    bb = fixed.BoundingBox()                       # the block and its floor are still there
    assert (bb.xlen, bb.ylen, bb.zlen) == pytest.approx((20, 10, 10))
    assert fixed.Volume() > piece.Volume() - 25.0


def test_a_piece_without_thin_webs_is_left_alone():
    piece = _finned(gap=2.0)
    fixed, rec = cut_thin_webs(piece, LIMIT, SKIN, island_max=5.0)
    assert fixed is piece and rec == {"cuts": 0, "removed_mm3": 0.0}


def _tab_on_a_web():
    """A 20 x 10 x 10 mm block and a 4 x 10 x 4 mm tab beside it (a flange corner) held only by a 0.3 mm plate."""
    from handcad.parts.geometry import fuse
    return fuse(box(0, 20, 0, 10, 0, 10), box(21, 25, 0, 10, 6, 10), box(19, 22, 0, 10, 9.7, 10))


def test_a_piece_hanging_on_a_web_is_dropped_with_it():
    piece = _tab_on_a_web()
    fixed, rec = cut_thin_webs(piece, LIMIT, SKIN, island_max=200.0)
    assert rec["cuts"] >= 1 and fixed.BoundingBox().xmax < 20.5          # the tab went with the web
    assert _wall(fixed) >= LIMIT and len(fixed.Solids()) == 1


def test_a_piece_holding_a_screw_boss_is_not_cut_off():
    piece = _tab_on_a_web()
    boss = [np.array([[22.0, 4.0, 6.0], [24.0, 6.0, 10.0]])]
    fixed, rec = cut_thin_webs(piece, LIMIT, SKIN, island_max=200.0, keep=boss)
    assert fixed is piece and rec["cuts"] == 0                        # left thin: the wall check refuses it
    fixed, rec = cut_thin_webs(piece, LIMIT, SKIN, island_max=50.0)    # nor one larger than island_max
    assert fixed is piece
