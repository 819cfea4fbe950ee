"""Printing without support: the overhang check on the geometry and PrusaSlicer's support grams (``--slice``)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fixtures_check import teardrop as _teardrop  # noqa: E402

from handcad.check import slicer as SL  # noqa: E402
from handcad.check.model import Model, PartGeom  # noqa: E402
from handcad.check.overhang import overhang_checks, unsupported  # noqa: E402
from handcad.core import mesh as M  # noqa: E402
from handcad.core.catalogue import material, printer_profile  # noqa: E402
from handcad.parts.tessellate import tessellate  # noqa: E402

pytestmark = pytest.mark.slow
NEEDS_SLICER = pytest.mark.skipif(SL.slicer_path() is None, reason="prusa-slicer not on PATH (apt-get install prusa-slicer)")


def box(x, y, z):
    import cadquery as cq
    return cq.Solid.makeBox(x[1] - x[0], y[1] - y[0], z[1] - z[0], cq.Vector(x[0], y[0], z[0]))


def ledge():
    """A 20 x 20 x 10 block with a 5 mm ledge sticking out at its top: 100 mm2 overhang."""
    return box((0, 20), (0, 20), (0, 10)).fuse(box((0, 20), (20, 25), (7, 10)))


def chamfer():
    """The same ledge carried by a 45 degree chamfer."""
    import cadquery as cq
    wedge = cq.Workplane("YZ").polyline([(20, 2), (25, 7), (25, 10), (20, 10)]).close().extrude(20).val()
    return box((0, 20), (0, 20), (0, 10)).fuse(wedge)


def roofed(w, d):
    """A 40 x 40 x 10 block with a closed w x d x 4 cavity: its roof is a bridge anchored all round."""
    return box((0, 40), (0, 40), (0, 10)).cut(box((20 - w / 2, 20 + w / 2), (20 - d / 2, 20 + d / 2), (3, 7)))


def holed(d, teardrop=False):
    """A 20 x 10 x 10 block with a horizontal hole of diameter d along y."""
    if teardrop:
        return box((0, 20), (0, 10), (0, 10)).cut(_teardrop((10, -0.1, 5), (0, 1, 0), d / 2, 10.2, (0, 0, 1)))
    import cadquery as cq
    return box((0, 20), (0, 10), (0, 10)).cut(cq.Solid.makeCylinder(d / 2, 10.2, cq.Vector(10, -0.1, 5), cq.Vector(0, 1, 0)))


def area(shape, limit=45.0):
    return unsupported(tessellate(shape), limit, printer_profile(None)["bridge_max_mm"])


def test_ledge_overhangs_and_a_chamfer_does_not():
    u = area(ledge())
    assert u["area_mm2"] == pytest.approx(100.0, rel=1e-3) and u["worst"][1] == pytest.approx(7.0)
    assert area(chamfer())["area_mm2"] == 0.0
    flat = box((0, 20), (0, 20), (0, 5))                    # the bottom face lies on the bed
    assert area(flat)["area_mm2"] == 0.0


def test_bridges_up_to_the_printer_span_pass():
    ok = area(roofed(20, 20))
    assert ok["area_mm2"] == 0.0 and ok["bridges"] == [pytest.approx(20.0, abs=0.6)]
    long_narrow = area(roofed(36, 10))                       # the span is the short way: 10 mm
    assert long_narrow["area_mm2"] == 0.0 and long_narrow["bridges"][0] == pytest.approx(10.0, abs=0.6)
    wide = area(roofed(30, 30))                              # 30 mm > bridge_max_mm 25
    assert wide["area_mm2"] == pytest.approx(900.0, rel=1e-3) and not wide["bridges"]


def test_small_round_holes_and_teardrops_pass_larger_round_holes_fail():
    assert area(holed(1.2))["area_mm2"] == 0.0 and area(holed(1.2))["small_holes"] == 1
    big = area(holed(1.6))
    assert big["area_mm2"] > 1.0 and big["small_holes"] == 0
    assert area(holed(2.4, teardrop=True))["area_mm2"] == 0.0


def test_overhang_row_names_the_part_and_the_material_limit():
    m = tessellate(ledge())
    g = PartGeom("ledge", "palm", "pla", 1, "palm", np.eye(4), {}, mesh_world=m, mesh_print=m)
    rep = overhang_checks(Model(design=None, parts={"ledge": g}, contacts={}, printer=printer_profile(None)))
    r = rep.results[0]
    assert (r.name, r.parts, r.ok, r.limit, r.unit) == ("overhang", ("ledge",), False, 0.0, "mm2")
    assert r.figure == pytest.approx(100.0, rel=1e-3) and "pla 45 deg" in r.note


def test_support_grams_are_summed_from_support_segments():
    gcode = ["G92 E0", ";TYPE:Perimeter", "G1 X1 Y1 E1.0", ";TYPE:Support material", "G1 X2 Y1 E1.5",
             "G1 E1.2", "G1 E1.5", "G1 X3 Y1 E2.0 ; a comment", "G92 E0", ";TYPE:Support material interface",
             "G1 X4 Y1 E0.25", ";TYPE:External perimeter", "G1 X5 Y1 E0.5"]
    assert SL.support_filament_mm(gcode) == pytest.approx(0.5 + 0.5 + 0.25)     # not the retraction's re-prime
    ini = SL.slicer_config(material("pla"), printer_profile(None))
    for line in ("support_material = 1", "support_material_auto = 1", "support_material_threshold = 44",
                 "dont_support_bridges = 1"):
        assert line in ini


@NEEDS_SLICER
@pytest.mark.parametrize("shape, support", [(ledge, True), (chamfer, False), (lambda: holed(1.2), False)])
def test_prusaslicer_support_agrees(tmp_path, shape, support):
    m = tessellate(shape())
    M.write_stl(tmp_path / "p.stl", m)
    r = SL.slice_part(tmp_path / "p.stl", material("pla"), printer_profile(None), tmp_path)
    assert r["ok"] and (r["support_g"] > 0.05) is support, r


def test_a_hole_through_a_bridge_hangs():
    """A hole through a roof: its perimeter is printed in the air (PrusaSlicer supports it)."""
    import cadquery as cq
    roof = roofed(10, 10)
    assert area(roof)["area_mm2"] == 0.0
    pierced = roof.cut(cq.Solid.makeCylinder(0.85, 4.0, cq.Vector(20, 20, 6.5)))
    assert area(pierced)["area_mm2"] == pytest.approx(100.0 - np.pi * 0.85 ** 2, rel=0.02)
    post = box((0, 40), (0, 40), (0, 10)).cut(box((15, 25), (15, 25), (3, 7))).fuse(box((19, 21), (19, 21), (2.9, 7.1)))
    assert area(post)["area_mm2"] == 0.0                       # a post standing under the roof anchors it


@NEEDS_SLICER
def test_prusaslicer_supports_a_hole_through_a_bridge(tmp_path):
    import cadquery as cq
    pierced = roofed(10, 10).cut(cq.Solid.makeCylinder(0.85, 4.0, cq.Vector(20, 20, 6.5)))
    M.write_stl(tmp_path / "p.stl", tessellate(pierced))
    r = SL.slice_part(tmp_path / "p.stl", material("pla"), printer_profile(None), tmp_path)
    assert r["support_g"] > 0.02, r


def _pulley(radius, **over):
    from handcad.core.catalogue import load_hardware
    from handcad.parts.params import PartParams
    from handcad.parts.pulley import pulley_local
    hw = load_hardware()
    return pulley_local(radius, hw.cable_servo, PartParams(**over), hw.finger_screw.clearance_diameter_mm)


@pytest.mark.parametrize("radius", [5.0, 7.2, 12.0])
def test_a_pulley_prints_without_support(radius):
    """The pulley stands on its lower flange; the upper flange's underside is a 40 deg chamfer: nothing
    overhangs, over the radii the layout uses. The broken input, the pulley as it was (a flat 1 mm upper flange
    standing 1.5 mm over the groove), hangs its ring in the air."""
    import cadquery as cq
    assert area(_pulley(radius))["area_mm2"] == 0.0
    R = radius + 1.5
    old = (cq.Solid.makeCylinder(R, 1.0).fuse(cq.Solid.makeCylinder(radius, 1.52, cq.Vector(0, 0, 0.99)))
           .fuse(cq.Solid.makeCylinder(R, 1.0, cq.Vector(0, 0, 2.5))))
    assert area(old)["area_mm2"] == pytest.approx(np.pi * (R * R - radius * radius), rel=0.02)


@NEEDS_SLICER
def test_prusaslicer_puts_no_support_under_the_pulley(tmp_path):
    m = tessellate(_pulley(7.2))
    M.write_stl(tmp_path / "p.stl", m)
    r = SL.slice_part(tmp_path / "p.stl", material("pla"), printer_profile(None), tmp_path)
    assert r["ok"] and r["support_g"] <= 0.05, r


def test_the_thumbs_links_print_on_their_side_without_support():
    """Each thumb link half stands on its side face: a flat extrusion of its profile (link 2 bent, the metacarpal
    trimmed by the hub plane, its chimney a fin across the full width), the bores teardrops (the chimney's mouth,
    the bore down the abduction axis and the root's bend included, for flat to steep metacarpals), the strip
    pocket's upper wall opened at 35 deg from the vertical: no overhang. The broken input, link 2's palmar half
    on its mating face as it was printed, hangs the bent tip's underside (several hundred mm2)."""
    from handcad.core.catalogue import load_hardware
    from handcad.design import schema as D
    from handcad.parts.finger import BED_PALMAR
    from handcad.parts.geometry import on_bed, transform
    from handcad.parts.params import PartParams
    from handcad.parts.thumb import build_thumb
    from handcad.design.poses import metacarpal_frame, open_abduction
    design = D.paper_design()
    parts = {p.name: p for p in build_thumb(design, PartParams(), load_hardware())}
    inv = np.linalg.inv(metacarpal_frame(design, open_abduction(design)))
    for name in ("thumb_link1_palmar", "thumb_link1_dorsal", "thumb_link2_palmar", "thumb_link2_dorsal"):
        p = parts[name]
        assert area(transform(p.shape, p.print_transform))["area_mm2"] == 0.0, name
    from dataclasses import replace
    for t2 in (5.0, 20.0, 70.0):     # the chimney on the abduction axis and the root's bend, flat to steep metacarpals
        d = replace(design, thumb=replace(design.thumb, theta_2t=t2))
        p = next(p for p in build_thumb(d, PartParams(), load_hardware()) if p.name == "thumb_link1_palmar")
        assert area(transform(p.shape, p.print_transform))["area_mm2"] == 0.0, t2
    p = parts["thumb_link2_palmar"]
    flat = area(transform(p.shape, on_bed(p.shape, inv, BED_PALMAR)))
    assert flat["area_mm2"] > 300.0


@NEEDS_SLICER
@pytest.mark.parametrize("name", ["thumb_link1_palmar", "thumb_link2_palmar"])
def test_prusaslicer_puts_no_support_under_the_thumbs_links(tmp_path, name):
    from handcad.core.catalogue import load_hardware
    from handcad.design import schema as D
    from handcad.parts.geometry import transform
    from handcad.parts.params import PartParams
    from handcad.parts.thumb import build_thumb
    p = next(p for p in build_thumb(D.paper_design(), PartParams(), load_hardware()) if p.name == name)
    M.write_stl(tmp_path / "p.stl", tessellate(transform(p.shape, p.print_transform)))
    r = SL.slice_part(tmp_path / "p.stl", material("pla"), printer_profile(None), tmp_path)
    assert r["ok"] and r["support_g"] <= 0.05, r
