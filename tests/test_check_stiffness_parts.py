"""The v1 fingers' claim "the base joint bends first", measured on their strip and PET meshes when a set has
no assembly record: ``stiffness`` per joint and ``stiffness_ratio`` K_base / K_distal <= 0.6 per finger.

The strip thinned at the base joint (to 0.6 of its width and by one 0.2 mm print layer off each face, to 0.8 mm:
its TPU 0.18 of the strip's stiffness) and the PET sheet's relief across it (parts/pet.py, sized by parts/finger.py's ``pet_relief`` for K_base /
K_distal = 0.15, under the 0.284 at which a freely closing finger bends its base first with the cable 2.6 mm
out at the base joint and 2.0 mm at the distal one) are what make it hold:
without them (the broken input: the strip narrowed only, rails as wide as the strip and a target the relief
never has to meet) the PET is 43 % of the base joint's stiffness and the ratio is 0.72. On
a narrow strip (a small hand's finger, its screws taking most of the width) the relief keeps one central
bridge."""
from types import SimpleNamespace

import numpy as np
import pytest

from handcad.check.limits import Limits
from handcad.check.model import PartGeom
from handcad.check.stiffness import parts_stiffness_checks
from handcad.core.catalogue import load_hardware
from handcad.design import schema as D
from handcad.parts.finger import build_finger, finger_geometries
from handcad.parts.params import PartParams
from handcad.parts.tessellate import tessellate


def _index_model(params):
    design = D.paper_design()
    hw = load_hardware()
    g = finger_geometries(design, params, hw)["index"]
    parts = {}
    for p in build_finger(design, "index", g, params, hw):
        if p.family in ("flexure", "pet_insert") or p.name == "index_link1_palmar":    # the shell: the arms
            parts[p.name] = PartGeom(p.name, p.family, p.material, p.quantity, p.body,
                                     np.asarray(p.print_transform, float), p.meta, mesh_world=tessellate(p.shape))
    return SimpleNamespace(parts=parts, design=design)


def _rows(rep, name):
    return {r.parts[0]: r for r in rep.results if r.name == name}


def test_relieved_pet_lets_the_base_joint_bend_first():
    rep = parts_stiffness_checks(_index_model(PartParams()), Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert ratio.ok and ratio.figure == pytest.approx(0.15, abs=0.005)
    k = _rows(rep, "stiffness")
    # hand computation, E w t^3 / 12 / L per layer, L = 3 mm: TPU 12 MPa x 4.6 mm x 1.2^3 (at the base 0.6 x 4.6
    # mm x 0.8^3), PET 4800 MPa x 4.6 mm x 0.125^3 (at the base one central bridge, 0.407 mm)
    tpu = lambda w, t: 12.0 * w * t ** 3 / 12 / 3.0
    pet = lambda w: 4800.0 * w * 0.125 ** 3 / 12 / 3.0
    assert k["index_distal"].figure == pytest.approx(tpu(4.6, 1.2) + pet(4.6), rel=0.01)
    assert k["index_base"].figure == pytest.approx(tpu(0.6 * 4.6, 0.8) + pet(0.407), rel=0.01)


def test_the_base_bends_first_is_checked_on_the_meshes():
    """``base_bends_first``: 0.150 < 0.284 (110 and 120 deg ranges: 12 / 55, times the arms 2.6 / 2.0) on the paper
    index; the strip as it was two stops ago (narrowed only, PET relieved to 0.55: K ratio 0.52) passes
    ``stiffness_ratio`` (<= 0.6) and fails it."""
    row = _rows(parts_stiffness_checks(_index_model(PartParams()), Limits()), "base_bends_first")["index"]
    assert row.ok and row.figure == pytest.approx(0.15, abs=0.005) and row.limit == pytest.approx(12 / 55 * 2.6 / 2.0)
    old = parts_stiffness_checks(_index_model(PartParams(base_joint_layers_off=0, base_stiffness_ratio_target=0.55)),
                                 Limits())
    assert _rows(old, "stiffness_ratio")["index"].ok
    row = _rows(old, "base_bends_first")["index"]
    assert not row.ok and row.figure == pytest.approx(0.52, abs=0.01)


def test_unrelieved_pet_fails_the_ratio():
    rep = parts_stiffness_checks(_index_model(PartParams(pet_relief_rail=2.3, base_stiffness_ratio_target=1.0,
                                                         base_joint_layers_off=0)),
                                 Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert not ratio.ok and ratio.figure == pytest.approx(0.72, abs=0.01)


def test_wide_rails_are_narrowed_to_the_target():
    """Rails asked 2.3 mm wide (no window left) are cut back to what the stiffness target allows."""
    rep = parts_stiffness_checks(_index_model(PartParams(pet_relief_rail=2.3)), Limits())
    assert _rows(rep, "stiffness_ratio")["index"].figure == pytest.approx(0.15, abs=0.005)


@pytest.mark.parametrize("width,kind", [(14.0, "bridge"), (17.0, "rails")])
def test_a_strip_keeps_the_base_joint_softer(width, kind):
    """A 4.6 mm strip (14 mm finger, the paper's) keeps one central PET bridge; a 7.6 mm one (17 mm finger) two
    narrowed rails: both at the target 0.15, measured on the meshes. Strips under 3.4 mm keep the 0.3 mm
    bridge and end above the target (below)."""
    params = PartParams(finger_width=width)
    model = _index_model(params)
    pet = model.parts["index_pet"].meta
    assert pet["base_relief_kind"] == kind and pet["base_joint_width_mm"] < 1.6
    rep = parts_stiffness_checks(model, Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert ratio.ok and ratio.figure == pytest.approx(0.15, abs=0.005)



@pytest.mark.parametrize("width", [10.6, 12.2, 14.0])
def test_the_pet_outline_is_the_cut_sheet(width):
    """What the laser cuts (the outline, even-odd rings) is the sheet the check measured: a valid polygon whose
    area x thickness is the PET mesh's volume, and no notch or window narrower than a few kerfs."""
    from shapely.geometry import Polygon

    from handcad.parts.finger import PET_WINDOW_MIN

    params, hw = PartParams(finger_width=width), load_hardware()
    design = D.paper_design()
    g = finger_geometries(design, params, hw)["index"]
    pet = next(p for p in build_finger(design, "index", g, params, hw) if p.family == "pet_insert")
    rings = [Polygon(r) for r in pet.outline]
    sheet = rings[0].difference(rings[1]) if len(rings) == 2 else rings[0]
    assert all(r.is_valid for r in rings) and sheet.is_valid
    mesh = tessellate(pet.shape)
    assert sheet.area * g.pet_thickness == pytest.approx(abs(mesh.volume), rel=1e-3)
    cut_w = g.strip_width - pet.meta["base_joint_width_mm"]
    assert cut_w >= PET_WINDOW_MIN - 1e-9


def test_the_strip_is_thinned_in_thickness_at_the_base_joint_only():
    """The section the check measures on the mesh: 0.6 x 4.6 mm by 0.8 mm at the base joint (one 0.2 mm TPU layer
    off each face: the notch ends on layer boundaries, so it prints as drawn), 4.6 x 1.2 at the distal one; 0.8 mm
    is above the flexure wall minimum the parts stage keeps."""
    from handcad.check.limits import FLEXURE_MIN_WALL_MM
    from handcad.check.stiffness import section
    from handcad.core.mesh import to_manifold
    from handcad.design import kinematics
    from handcad.parts.finger import FLEXURE_MIN_THICKNESS_MM
    assert FLEXURE_MIN_THICKNESS_MM == FLEXURE_MIN_WALL_MM
    model = _index_model(PartParams())
    strip = model.parts["index_flexure"]
    frame = kinematics.finger_base2world(model.design, "index")
    man = to_manifold(strip.mesh_world)
    w, t, n = section(man, frame, 0.0)
    assert (w, t, n) == (pytest.approx(0.6 * 4.6, abs=1e-3), pytest.approx(0.8, abs=1e-3), 1)
    # printed (the strip as its STL stands on the bed) every face lies on a 0.2 mm layer boundary: 0, 0.2 (the
    # dorsal notch's roof), 1.0 (the palmar notch's floor) and 1.2
    from handcad.core.mesh import transformed
    z = transformed(strip.mesh_world, strip.print_transform).vertices[:, 2]
    z = z - z.min()
    assert sorted({round(float(v), 6) for v in z}) == [0.0, 0.2, 1.0, 1.2]
    w, t, n = section(man, frame, model.design.fingers["index"].l1)
    assert (w, t) == (pytest.approx(4.6, abs=1e-3), pytest.approx(1.2, abs=1e-3))
    assert strip.meta["base_joint_thickness_mm"] == pytest.approx(0.8)
    with pytest.raises(Exception, match="base_joint_layers_off = 2: thins the 1.2 mm strip to 0.40 mm"):
        finger_geometries(D.paper_design(), PartParams(base_joint_layers_off=2), load_hardware())


@pytest.mark.parametrize("width", [10.4, 10.6])
def test_the_narrowest_strips_keep_the_least_pet_and_stay_under_the_flexion_order_ratio(width):
    """1.0 mm (the narrowest link_geom builds) and 1.2 mm strips: 0.3 mm of PET (PET_KEEP_MIN) is more than the 0.15
    target allows; they keep it and end at 0.216 and 0.200, still under the 0.284 of ``base_bends_first`` (and
    under the 0.218 of equal cable arms), rather than being refused."""
    from handcad.parts.finger import PET_KEEP_MIN
    model = _index_model(PartParams(finger_width=width))
    assert model.parts["index_pet"].meta["base_joint_width_mm"] == pytest.approx(PET_KEEP_MIN)
    rep = parts_stiffness_checks(model, Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert ratio.ok and 0.19 <= ratio.figure < 0.218
    assert _rows(rep, "base_bends_first")["index"].ok


def test_the_base_joints_larger_arm_is_built_and_probed():
    """Link 1's cable channel slopes from 2.6 mm palmar of the strip at the base joint (as far out as the 0.8 mm
    palmar wall allows) to 2.0 mm at the distal joint: ``cable_channel`` sweeps the cable along that line and
    finds it clear; the broken input (the channel drawn straight at 2.0 mm, the meta still claiming 2.6 at the
    base) leaves PLA in the cable's way, and ``base_bends_first`` would have used an arm that is not there."""
    from dataclasses import replace

    from handcad.check.part import part_checks
    params, hw, design = PartParams(), load_hardware(), D.paper_design()
    g = finger_geometries(design, params, hw)["index"]
    assert (-g.channel_y_base, -g.channel_y) == (pytest.approx(2.6), pytest.approx(2.0))
    assert -g.channel_y_base + g.channel_diameter / 2 + params.cable_wall == pytest.approx(g.thickness / 2)

    def shell(geom):
        p = next(p for p in build_finger(design, "index", geom, params, hw) if p.name == "index_link1_palmar")
        pg = PartGeom(p.name, p.family, p.material, 1, p.body, np.eye(4), dict(p.meta), mesh_world=tessellate(p.shape))
        pg.mesh_print = pg.mesh_world
        return pg

    def channel_rows(pg):
        return [r for r in part_checks(pg, Limits(), design).results if r.name == "cable_channel" and r.unit == "mm3 cut"]
    good = channel_rows(shell(g))
    assert good and all(r.ok for r in good)
    straight = shell(replace(g, channel_y_base=g.channel_y))
    straight.meta["base_moment_arm_mm"] = -g.channel_y_base
    bad = channel_rows(straight)
    assert bad and not any(r.ok for r in bad) and bad[0].figure > 1.0
