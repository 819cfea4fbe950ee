"""Every servo mount is screwed to its wall (issue 13): two screws from outside the hand through the palm's
back wall (or a rim, a flange relieved round the head) into bosses at the plate's wall end, where the case is
not. Measured on the geometry by the record's screw checks (thread engagement, tip clearance, floor, shank,
head, bearing, driver access) and the retention graph. Broken inputs first: a wall inside the plate gives no
site; the plate without its bosses gives the screws no thread; the record without the wall screws leaves the
servos, pulleys and the thumb unheld."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handcad.core.catalogue import load_hardware
from handcad.parts import servo as sv
from handcad.parts.geometry import world_bounds
from handcad.parts.palm.layout import vertical_servo
from handcad.parts.params import PartParams

P = PartParams()
HW = load_hardware()
S = HW.cable_servo
PILOT = HW.finger_screw.tap_diameter_mm


def _frame(direction=1):
    return vertical_servo(S, direction, 0.0, 0.0, 0.0, P)


def test_a_wall_inside_the_plate_gives_no_screw_site():
    T = _frame()
    plate = world_bounds(T, sv.plate_bounds(S, P))
    assert sv.mount_screw_sites(S, P, T, 0.5 * (plate[0, 1] + plate[1, 1]), PILOT) == []


@pytest.mark.parametrize("direction", [1, -1])
def test_a_vertical_servos_mount_takes_a_screw_beyond_each_end_of_the_case(direction):
    """The case's cut-out reaches the boss's depth: one boss and one screw in each tab region (outside the case
    along the long axis, world z), on the face away from the flange, the screw along y into the mount."""
    T = _frame(direction)
    plate = world_bounds(T, sv.plate_bounds(S, P))
    case = world_bounds(T, sv.cutout_bounds(S, P))
    for wall, into in ((plate[1, 1] + 4.0, -1.0), (plate[0, 1] - 4.0, 1.0)):
        sites = sv.mount_screw_sites(S, P, T, wall, PILOT)
        assert len(sites) == 2
        zs = sorted(st["at"][2] for st in sites)
        assert zs[0] < case[0, 2] and zs[1] > case[1, 2]                  # beyond the case's ends
        for st in sites:
            assert np.allclose(st["axis"], [0, into, 0]) and st["at"][1] == wall
            b = st["box"]
            assert b[0, 2] >= plate[0, 2] - 1e-9 and b[1, 2] <= plate[1, 2] + 1e-9
            assert b[1, 1] - b[0, 1] == pytest.approx(P.mount_boss_depth)
            # the boss stands on the side away from the flange (the shaft's): -direction along x
            shaft = T[:3, 2]
            assert np.dot(st["up"], shaft) < 0
            assert (b[1, 0] - b[0, 0]) == pytest.approx(P.mount_plate_thickness + P.mount_boss_extra)


def test_a_plate_reaching_past_its_case_takes_two_screws_in_one_boss():
    """The abduction servo's plate runs along its long axis to the wall: beyond the case, one boss across the
    plate's end takes two screws."""
    from handcad.core.frames import frame
    T = frame(np.array([0.0, 1.0, 0.0]), np.array([-1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.zeros(3))
    plate = world_bounds(T, sv.plate_bounds(S, P))
    sites = sv.mount_screw_sites(S, P, T, plate[1, 1] + 20.0, PILOT)
    assert len(sites) == 2 and sites[0]["box"] is sites[1]["box"]
    xs = sorted(st["at"][0] for st in sites)
    assert xs[0] < 0 < xs[1]


@pytest.mark.slow
def test_every_servo_mount_is_screwed_to_its_wall_and_the_checks_prove_it(v2_paper_set):
    """The paper set (palm layout): two wall screws per mount, each passing every screw check of the record;
    the retention graph reaches every servo, mount, pulley and thumb part (only the pinky's pad, a snap gap,
    stays). Broken inputs: the record without the wall screws leaves the mounts and what hangs on them
    unreached; a mount drawn without its bosses gives its screws no thread."""
    from handcad.check import fastening as FA
    from handcad.check import screws as SC
    from handcad.check.limits import Limits
    from handcad.check.model import load_model, read_manifest
    from handcad.check.record import read_assembly
    _, parts, out = v2_paper_set
    manifest = read_manifest(out)
    rows = manifest["checks"]["checks"]
    rec = read_assembly(manifest["assembly"])
    wall = [f for f in rec.fastenings if f.kind == "screw" and f.screw.into.startswith("servo_mount_")]
    mounts = sorted(n for n in parts if n.startswith("servo_mount_"))
    assert len(mounts) == 5 and sorted({f.screw.into for f in wall}) == mounts
    assert all(sum(f.screw.into == m for f in wall) == 2 for m in mounts)
    ids = {f.id for f in wall}
    mine = [r for r in rows if r["parts"] and r["parts"][0] in ids]
    assert {r["name"] for r in mine} >= {"screw_engagement", "screw_tip_clearance", "screw_floor", "screw_clearance",
                                         "screw_head", "screw_bearing", "tool_access"}
    assert all(r["ok"] for r in mine), [r for r in mine if not r["ok"]]
    (ret,) = [r for r in rows if r["name"] == "retention" and r["figure"] is not None]
    assert list(ret["parts"]) == ["pinky_link2_pad"]
    # broken: the record without the wall screws
    model = load_model(out, manifest)
    passed = {f.id: True for f in rec.fastenings}
    cut_rec = dataclasses.replace(rec, fastenings=[f for f in rec.fastenings if f.id not in ids])
    (row, *_) = FA.retention(model, cut_rec, {i: ok for i, ok in passed.items() if i not in ids}).results
    assert not row.ok and set(mounts) | {"servo_index", "pulley_index", "thumb_base"} <= set(row.parts)
    # broken: the index mount without its bosses (cut back to the plate's slab): the screws find no thread
    import manifold3d
    g = model.parts["servo_mount_index"]
    lo, hi = (np.asarray(v, float) for v in g.mesh_world.bounds)
    t = P.mount_plate_thickness
    plate_x = (hi[0] - t, hi[0]) if _shaft_x(parts) > 0 else (lo[0], lo[0] + t)      # the flange's side
    slab = manifold3d.Manifold.cube((plate_x[1] - plate_x[0], *(hi[1:] - lo[1:] + 2))).translate((plate_x[0], *(lo[1:] - 1)))
    broken = dataclasses.replace(model, parts=dict(model.parts, servo_mount_index=dataclasses.replace(g, _man=g.manifold ^ slab)))
    lim = Limits.for_printer(model.printer)
    for f in wall:
        if f.screw.into == "servo_mount_index":
            assert any(r.name == "screw_engagement" and not r.ok for r in SC.screw_geometry(f, broken, lim).results)
            assert all(r.ok for r in SC.screw_geometry(f, model, lim).results if r.name == "screw_engagement")


def _shaft_x(parts) -> float:
    """+1 when the index servo's shaft (its flange face, the plate's side the bosses are not on) points +x."""
    pul = parts["pulley_index"].shape.BoundingBox()
    mnt = parts["servo_mount_index"].shape.BoundingBox()
    return 1.0 if pul.xmin > mnt.xmax else -1.0
