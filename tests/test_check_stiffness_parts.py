"""The v1 fingers' claim "the base joint bends first", measured on their strip and PET meshes when a set has
no assembly record: ``stiffness`` per joint and ``stiffness_ratio`` K_base / K_distal <= 0.6 per finger.

The PET sheet's relief across the base joint (parts/pet.py, sized by parts/finger.py's ``pet_relief``) is what
makes it hold: without it (the broken input: rails as wide as the strip and a target the relief never has to
meet) the PET is 43 % of the base joint's stiffness and the ratio is 0.72. On a narrow strip (a small hand's
finger, its screws taking most of the width) two full rails were most of the sheet: the smallest supported
hand (120 x 48 mm) was refused at 0.725; the relief keeps less PET there, as one central bridge."""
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
        if p.family in ("flexure", "pet_insert"):
            parts[p.name] = PartGeom(p.name, p.family, p.material, p.quantity, p.body,
                                     np.asarray(p.print_transform, float), p.meta, mesh_world=tessellate(p.shape))
    return SimpleNamespace(parts=parts, design=design)


def _rows(rep, name):
    return {r.parts[0]: r for r in rep.results if r.name == name}


def test_relieved_pet_lets_the_base_joint_bend_first():
    rep = parts_stiffness_checks(_index_model(PartParams()), Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert ratio.ok and ratio.figure == pytest.approx(0.52, abs=0.01)
    k = _rows(rep, "stiffness")
    # hand computation, E w t^3 / 12 / L: TPU 12 MPa x 4.6 mm (x 0.6 notched) x 1.2^3, PET 4800 x 4.6 (rails 1.6) x 0.125^3
    tpu, pet = 12.0 * 1.2 ** 3 / 12 / 3.0, 4800.0 * 0.125 ** 3 / 12 / 3.0
    assert k["index_distal"].figure == pytest.approx(4.6 * (tpu + pet), rel=0.01)
    assert k["index_base"].figure == pytest.approx(0.6 * 4.6 * tpu + 1.6 * pet, rel=0.01)


def test_unrelieved_pet_fails_the_ratio():
    rep = parts_stiffness_checks(_index_model(PartParams(pet_relief_rail=2.3, base_stiffness_ratio_target=1.0)),
                                 Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert not ratio.ok and ratio.figure == pytest.approx(0.72, abs=0.01)


def test_wide_rails_are_narrowed_to_the_target():
    """Rails asked 2.3 mm wide (no window left) are cut back to what the stiffness target allows."""
    rep = parts_stiffness_checks(_index_model(PartParams(pet_relief_rail=2.3)), Limits())
    assert _rows(rep, "stiffness_ratio")["index"].figure == pytest.approx(0.55, abs=0.01)


@pytest.mark.parametrize("width,kind", [(10.6, "bridge"), (12.2, "rails")])
def test_a_narrow_strip_keeps_the_base_joint_softer(width, kind):
    """A 1.2 mm strip (10.6 mm finger) keeps one central PET bridge; a 2.8 mm one (12.2 mm finger) two narrowed
    rails: both at the target 0.55, measured on the meshes. Two full 0.8 mm rails gave 0.72 and 0.63."""
    params = PartParams(finger_width=width)
    model = _index_model(params)
    pet = model.parts["index_pet"].meta
    assert pet["base_relief_kind"] == kind and pet["base_joint_width_mm"] < 1.6
    rep = parts_stiffness_checks(model, Limits())
    ratio = _rows(rep, "stiffness_ratio")["index"]
    assert ratio.ok and ratio.figure == pytest.approx(0.55, abs=0.01)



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
