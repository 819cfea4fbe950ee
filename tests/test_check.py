"""handcad.check and `handcad check`: every check can fail, and names the part, figure and limit."""
from __future__ import annotations

import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fixtures_check as FX  # noqa: E402

from handcad.check import slicer as SL  # noqa: E402
from handcad.check.limits import FLEXURE_MIN_WALL_MM, Limits  # noqa: E402
from handcad.check.mating import cable_route_checks, contact_checks, static_overlap  # noqa: E402
from handcad.check.model import Model, PartGeom, load_model  # noqa: E402
from handcad.check.motion import motion_checks  # noqa: E402
from handcad.check.part import part_checks  # noqa: E402
from handcad.check.report import ChecksFailed, Report  # noqa: E402
from handcad.check.run import check_folder  # noqa: E402
from handcad.core import mesh as M  # noqa: E402
from handcad.core.catalogue import material, printer_profile  # noqa: E402
from handcad.parts.tessellate import tessellate  # noqa: E402

pytestmark = pytest.mark.slow
LIMITS = Limits()


@pytest.fixture(scope="module")
def fake_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("fake") / "set"
    manifest = FX.export_fake(out)
    return out, manifest


@pytest.fixture(scope="module")
def fake_model(fake_set):
    out, _ = fake_set
    return load_model(out, json.loads((out / "manifest.json").read_text()))


def copy_set(fake_set, tmp_path) -> Path:
    dst = tmp_path / "copy"
    shutil.copytree(fake_set[0], dst)
    return dst


def geom(mesh, name="p", family="palm", material="pla", meta=None):
    return PartGeom(name=name, family=family, material=material, quantity=1, body="palm",
                      print_transform=np.eye(4), meta=meta or {}, mesh_world=mesh, mesh_print=mesh)


def box_mesh(extents, at=(0, 0, 0)):
    import trimesh
    m = trimesh.creation.box(extents)
    m.apply_translation(at)
    return m


def failed(rep, name):
    return [r for r in rep.results if r.name == name and not r.ok]


def passed(rep, name):
    return [r for r in rep.results if r.name == name and r.ok]


# --- per part ---------------------------------------------------------------------

def test_good_box_passes_every_part_check():
    rep = part_checks(geom(box_mesh((20, 10, 5)), meta={"genus": 0}), LIMITS)
    assert rep.ok, rep.table()
    assert {r.name for r in rep.results} >= {"manifold", "one_body", "genus", "volume", "bed_fit", "wall_thickness"}
    vol = next(r for r in rep.results if r.name == "volume")
    assert vol.figure == pytest.approx(1000.0) and vol.unit == "mm3"


def test_mesh_with_a_hole_fails_manifold():
    import trimesh
    m = box_mesh((10, 10, 10))
    m = trimesh.Trimesh(m.vertices, m.faces[1:], process=False)
    rep = part_checks(geom(m, name="holed"), LIMITS)
    bad = failed(rep, "manifold")
    assert bad and bad[0].parts == ("holed",) and bad[0].figure > 0 and bad[0].limit == 0
    assert "NotManifold" in bad[0].note


def test_two_shells_in_one_file_fail_one_body(tmp_path):
    import trimesh
    two = trimesh.util.concatenate([box_mesh((5, 5, 5)), box_mesh((5, 5, 5), at=(20, 0, 0))])
    M.write_stl(tmp_path / "two.stl", two)
    rep = part_checks(geom(M.read_stl(tmp_path / "two.stl"), name="twins"), LIMITS)
    bad = failed(rep, "one_body")
    assert bad and bad[0].figure == 2 and bad[0].limit == 1 and bad[0].parts == ("twins",)


def test_half_millimetre_wall_fails_but_not_on_a_flexure():
    import cadquery as cq
    shell = cq.Workplane().box(30, 20, 10).faces(">Z").shell(-0.5).val()
    m = tessellate(shell)
    rep = part_checks(geom(m, name="thin"), LIMITS)
    bad = failed(rep, "wall_thickness")
    assert bad, rep.table()
    assert bad[0].figure == pytest.approx(0.5, abs=0.03) and bad[0].limit == pytest.approx(0.8)
    assert bad[0].unit == "mm" and "world" in bad[0].note
    flex = part_checks(geom(m, name="thin", family="flexure", material="tpu"), LIMITS)
    ok = passed(flex, "wall_thickness")
    assert ok and ok[0].limit == pytest.approx(FLEXURE_MIN_WALL_MM)


def test_sharp_edge_is_not_a_thin_wall():
    import cadquery as cq
    wedge = cq.Workplane("XY").polyline([(0, 0), (20, 0), (0, 8)]).close().extrude(10).val()   # 21.8 deg edge
    rep = part_checks(geom(tessellate(wedge), name="wedge"), LIMITS)
    assert passed(rep, "wall_thickness"), rep.table()
    sliver = cq.Workplane("XY").polyline([(0, 0), (40, 0), (0, 4)]).close().extrude(10).val()   # 5.7 deg: a wall
    assert failed(part_checks(geom(tessellate(sliver), name="sliver"), LIMITS), "wall_thickness")


def test_thin_zone_from_meta_has_its_own_minimum():
    import cadquery as cq
    m = tessellate(cq.Workplane().box(30, 20, 10).faces(">Z").shell(-0.5).val())
    zone = {"box": [[-20, -20, -20], [20, 20, 20]], "min_wall_mm": 0.45}
    rep = part_checks(geom(m, meta={"thin_zones": [zone]}), LIMITS)
    assert passed(rep, "wall_thickness"), rep.table()


def test_part_larger_than_the_bed_fails_bed_fit():
    rep = part_checks(geom(box_mesh((300, 20, 20)), name="huge"), LIMITS)
    bad = failed(rep, "bed_fit")
    assert bad and bad[0].figure[0] == pytest.approx(300) and bad[0].limit == [220.0, 220.0, 250.0]
    mk3 = Limits.for_printer(printer_profile("prusa_mk3s"))
    assert failed(part_checks(geom(box_mesh((240, 20, 220))), mk3), "bed_fit")
    assert passed(part_checks(geom(box_mesh((240, 20, 200))), mk3), "bed_fit")


def test_wrong_genus_fails():
    rep = part_checks(geom(box_mesh((10, 10, 10)), meta={"genus": 1}), LIMITS)
    bad = failed(rep, "genus")
    assert bad and bad[0].figure == 0 and bad[0].limit == 1


def test_narrow_cable_channel_fails():
    from handcad.design import schema as D
    parts = {p.name: p for p in FX.build_parts(D.paper_design(), channel_clear_mm=1.2)}
    p = parts["index_proximal"]
    g = PartGeom(p.name, p.family, p.material, 1, p.body, np.eye(4), p.meta, mesh_world=tessellate(p.shape))
    g.mesh_print = g.mesh_world
    bad = failed(part_checks(g, LIMITS), "cable_channel")
    assert bad and bad[0].figure > LIMITS.tolerances.collision_mm3 and "tendon" in bad[0].note


def test_fastener_hole_blocked_fails_open_passes():
    import cadquery as cq
    plate = tessellate(cq.Workplane().box(20, 20, 4).faces(">Z").workplane().hole(2.4).val())
    hole = {"name": "M2", "center": [0, 0, 0], "axis": [0, 0, 1], "length_mm": 4.0, "fastener_d_mm": 2.0}
    assert passed(part_checks(geom(plate, meta={"holes": [hole]}), LIMITS), "fastener_hole")
    bad = failed(part_checks(geom(plate, meta={"holes": [dict(hole, fastener_d_mm=3.0)]}), LIMITS), "fastener_hole")
    assert bad and bad[0].figure > 1.0


# --- pairs --------------------------------------------------------------------------

def _model(parts, contacts=None):
    return Model(design=None, parts={g.name: g for g in parts}, contacts=contacts or {},
                   printer=printer_profile(None))


def test_two_overlapping_parts_fail_static_overlap():
    a = geom(box_mesh((10, 10, 10)), name="a")
    b = geom(box_mesh((10, 10, 10), at=(5, 0, 0)), name="b")
    rep = static_overlap(_model([a, b]), LIMITS)
    bad = failed(rep, "static_overlap")
    assert bad and bad[0].parts == ("a", "b") and bad[0].figure == pytest.approx(500.0, rel=1e-3)
    b2 = geom(box_mesh((10, 10, 10), at=(10.5, 0, 0)), name="b")
    assert static_overlap(_model([a, b2]), LIMITS).ok


def test_cable_route_through_a_part_fails_and_names_it():
    wall = geom(box_mesh((10, 10, 10)), name="wall")
    route = {"servo": "index", "points": [[-20, 0, 0], [-20, 0, 20], [20, 0, 20]],
             "fleet_angle_deg": 0.0, "fleet_limit_deg": 5.0}
    owner = geom(box_mesh((2, 2, 2), at=(0, 30, 0)), name="palm_lower", meta={"cable_routes": [route], "cable_diameter_mm": 0.5})
    guide = geom(box_mesh((2.6, 2, 2.6), at=(-18.3, 0, 18.3)), name="guide")     # inside the turn, 0.4 mm off the cable
    assert cable_route_checks(_model([wall, owner, guide]), LIMITS).ok
    through = dict(route, points=[[-20, 0, 0], [20, 0, 0]])
    owner.meta["cable_routes"] = [through]
    bad = failed(cable_route_checks(_model([wall, owner]), LIMITS), "cable_route")
    assert bad and bad[0].parts == ("wall",) and bad[0].figure == pytest.approx(10 * math.pi * 0.25 ** 2, rel=0.05)
    owner.meta["cable_routes"] = [dict(route, fleet_angle_deg=7.0), dict(route, servo="thumb_flexion", entry_face_angle_deg=5.0)]
    rep = cable_route_checks(_model([wall, owner]), LIMITS)
    assert [r.figure for r in failed(rep, "cable_fleet_angle")] == [7.0]
    assert [r.figure for r in failed(rep, "cable_entry_angle")] == [5.0]


def test_a_cable_turning_in_the_air_is_not_held():
    """``cable_bend_held``: a route's turn rests on a guide (a hole's edge, a tube's mouth): palm material within
    its bore's radius + 0.3 mm of the turn's point on the inside of the turn. Broken input: the same turn with
    the guide block moved 1.5 mm away (the cable would turn in the air); and on the guide's outside."""
    route = {"servo": "index", "points": [[-20, 0, 0], [-20, 0, 20], [20, 0, 20]], "bore_radius_mm": 0.6,
             "fleet_angle_deg": 0.0, "fleet_limit_deg": 5.0}
    owner = geom(box_mesh((2, 2, 2), at=(0, 30, 0)), name="palm_lower", meta={"cable_routes": [route], "cable_diameter_mm": 0.5})
    for at, ok in (((-18.3, 0, 18.3), True), ((-17.2, 0, 17.2), False), ((-21.7, 0, 21.7), False)):
        guide = geom(box_mesh((2.6, 2, 2.6), at=at), name="guide")
        rows = [r for r in cable_route_checks(_model([owner, guide]), LIMITS).results if r.name == "cable_bend_held"]
        assert len(rows) == 1 and rows[0].ok is ok and "turns 90.0 deg" in rows[0].note, (at, rows)


def test_contact_clearance_range():
    a = geom(box_mesh((10, 10, 10)), name="slot")
    for x, ok in ((10.2, True), (10.6, False), (9.0, False)):
        b = geom(box_mesh((10, 10, 10), at=(x, 0, 0)), name="strip")
        rep = contact_checks(_model([a, b], {("slot", "strip"): (0.1, 0.3)}), LIMITS)
        r = rep.results[0]
        assert r.name == "contact_clearance" and r.ok is ok and r.limit == [0.1, 0.3], (x, r)


# --- the whole set ------------------------------------------------------------------

def test_fake_set_passes_every_check(fake_set):
    out, manifest = fake_set
    rep = check_folder(out, poses=FX.FakeAssembly())
    assert rep.ok, rep.table(only_failures=True)
    names = {r.name for r in rep.results}
    assert names >= {"file_hash", "manifold", "one_body", "volume", "bed_fit", "wall_thickness", "cable_channel",
                     "contact_clearance", "static_overlap", "motion_collision", "finger_gap", "finger_palm_gap",
                     "pinch", "grasp_size"}
    for r in rep.results:
        d = r.to_dict()
        assert set(d) == {"name", "parts", "ok", "figure", "limit", "unit", "note"}
    pinch = [r for r in rep.results if r.name == "pinch"]
    assert {r.parts[0] for r in pinch} == {"index_link2", "middle_link2"}
    assert all(r.figure <= 1.0 for r in pinch)
    g = rep.info["grasp"]
    assert g["geometry_mm"] > 0 and g["kinematic_d_max_obj_mm"] == pytest.approx(125.6, abs=0.5)
    assert manifest["checks"]["ok"] and manifest["checks"]["n_failed"] == 0


def test_finger_hitting_its_neighbour_fails_motion(fake_model):
    rep = motion_checks(fake_model, Limits(), FX.FakeAssembly(crash=True))
    bad = failed(rep, "motion_collision")
    assert bad, rep.table()
    pairs = {frozenset(r.parts) for r in bad}
    assert any(any(p.startswith("index") for p in pr) and any(p.startswith("middle") for p in pr) for pr in pairs)
    assert all(r.figure > LIMITS.tolerances.collision_mm3 and "closing" in r.note for r in bad)
    gap = [r for r in rep.results if r.name == "finger_gap" and r.parts == ("index", "middle")][0]
    assert not gap.ok and gap.figure == 0


def test_thumb_too_short_to_meet_the_fingers_fails_pinch(tmp_path):
    from handcad.design import schema as D
    d = D.paper_design()
    parts = FX.build_parts(d, thumb_tip_cut_mm=20.0)
    man = FX.export_fake(tmp_path / "short", parts=parts, force=True, step=False)
    bad = [c for c in man["checks"]["checks"] if not c["ok"]]
    assert {c["name"] for c in bad} == {"pinch"}
    assert all(c["figure"] > 1.0 and c["parts"][1] == "thumb_link2" for c in bad)


def test_tampered_stl_fails_hash_and_cli_exits_1(fake_set, tmp_path, capsys):
    from handcad import cli
    dst = copy_set(fake_set, tmp_path)
    stl = dst / "parts/pla/palm.stl"
    data = bytearray(stl.read_bytes())
    data[100] ^= 0x01
    stl.write_bytes(bytes(data))
    rep = check_folder(dst, poses=FX.FakeAssembly(), motion=False)
    bad = failed(rep, "file_hash")
    assert [r.parts for r in bad] == [("parts/pla/palm.stl",)]
    assert cli.main(["check", str(dst), "--no-motion"]) == 1
    err = capsys.readouterr().err
    assert "file_hash parts/pla/palm.stl" in err


def test_missing_file_fails(fake_set, tmp_path, capsys):
    from handcad import cli
    dst = copy_set(fake_set, tmp_path)
    (dst / "parts/pla/thumb_distal.stl").unlink()
    rep = check_folder(dst, poses=FX.FakeAssembly(), motion=False)
    assert [r.parts for r in failed(rep, "file_present")] == [("parts/pla/thumb_distal.stl",)]
    assert [r.parts for r in failed(rep, "part_geometry")] == [("thumb_distal",)]
    assert cli.main(["check", str(dst), "--no-motion"]) == 1


def test_intact_copy_exits_0(fake_set, tmp_path, capsys):
    from handcad import cli
    dst = copy_set(fake_set, tmp_path)
    assert cli.main(["check", str(dst), "--no-motion", "--all"]) == 0
    out = capsys.readouterr().out
    assert " 0 failed" in out and "wall_thickness" in out
    assert cli.main(["check", str(dst), "--no-motion", "--all", "--printer", "prusa_mini"]) == 0
    assert "180" in capsys.readouterr().out                      # the bed limit of that printer
    assert cli.main(["check", str(dst), "--printer", "nope"]) == 2


def test_unusable_input_exits_2(tmp_path, capsys):
    from handcad import cli
    assert cli.main(["check", str(tmp_path / "nope")]) == 2
    (tmp_path / "file.txt").write_text("x")
    assert cli.main(["check", str(tmp_path / "file.txt")]) == 2
    (tmp_path / "empty").mkdir()
    assert cli.main(["check", str(tmp_path / "empty")]) == 2
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad/manifest.json").write_text("{not json")
    assert cli.main(["check", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert err.count("handcad: error:") == 4 and "manifest.json" in err


def test_report_table_names_failures():
    rep = Report()
    rep.add("wall_thickness", ("shell",), False, 0.5, 0.8, "mm", "at (1, 2, 3) world")
    rep.add("volume", ("shell",), True, 10.0, "> 0", "mm3")
    text = rep.table()
    assert "FAIL  wall_thickness" in text and "1 passed, 1 failed" in text
    assert "shell" in ChecksFailed(rep).args[0] and ChecksFailed(rep).exit_code == 1


# --- slicer ---------------------------------------------------------------------------

def test_slicer_config_sets_density():
    ini = SL.slicer_config(material("pla"), printer_profile(None))
    assert "filament_density = 1.24" in ini and "bed_shape = 0x0,220x0,220x220,0x220" in ini
    tpu = SL.slicer_config(material("tpu"), printer_profile(None))
    assert "fill_density = 100%" in tpu and "fill_pattern = rectilinear" in tpu


@pytest.mark.skipif(SL.slicer_path() is None, reason="prusa-slicer not on PATH (apt-get install -y prusa-slicer)")
def test_slicer_grams_and_time(tmp_path):
    M.write_stl(tmp_path / "cube.stl", box_mesh((20, 20, 20), at=(0, 0, 10)))
    r = SL.slice_part(tmp_path / "cube.stl", material("pla"), printer_profile(None), tmp_path)
    assert r["ok"] and 2.0 < r["grams"] < 10.0 and r["seconds"] > 60
    # 8000 mm3 of PLA at 1.24 g/cm3 would be 9.9 g solid: the infill makes it lighter
    assert r["grams"] < 8.0 * 1.24


@pytest.mark.skipif(SL.slicer_path() is None, reason="prusa-slicer not on PATH (apt-get install -y prusa-slicer)")
def test_check_slice_records_every_stl(fake_set, fake_model):
    out, manifest = fake_set
    rep = SL.slicer_checks(fake_model, out, manifest)
    assert rep.ok, rep.table()
    assert {r.parts[0] for r in rep.results} == {p["name"] for p in manifest["parts"] if p["file"]}
    assert rep.info["slicer"]["pla"]["grams"] > 50


def test_without_slicer_the_check_says_why(fake_set, fake_model, monkeypatch):
    monkeypatch.setattr(SL, "slicer_path", lambda: None)
    rep = SL.slicer_checks(fake_model, *fake_set)
    assert not rep.ok and "prusa-slicer not found" in rep.results[0].note


def test_grasp_kinematic_d_max_is_the_stored_objective_else_the_model():
    """The grasp check reads d_max,obj from the design's stored objective (opt.json) and works it out with
    the design's objective model only when none is stored (the paper's design), never running the optimizer."""
    from handcad.check.grasp import kinematic_d_max
    from handcad.design import objective as H
    from handcad.design import schema as D
    from handcad.design.context import context_of
    paper = D.paper_design()
    assert paper.objective is None
    assert kinematic_d_max(paper)["d_max_obj_mm"] == pytest.approx(H.report(paper, context_of(paper))["d_max_obj_mm"])
    stored = paper.with_(objective={"d_max_obj_mm": 99.5})
    assert kinematic_d_max(stored) == {"d_max_obj_mm": 99.5}
    assert "error" in kinematic_d_max(paper.with_(objective={"d_max_obj_mm": "x"}))


def test_grasp_size_fails_without_a_closed_palm_instead_of_crashing(fake_model, monkeypatch):
    """A palm part whose mesh is not closed makes the palm body empty: the grasp row fails (its own manifold
    check names the part), it does not raise (an L160 x 64 hand did: IndexError in the surface sampling)."""
    import manifold3d

    from handcad.check import grasp as G
    from handcad.check.posed import Posed
    real = G.body_manifold
    monkeypatch.setattr(G, "body_manifold", lambda model, at, body: manifold3d.Manifold() if body == "palm"
                        else real(model, at, body))
    posed = Posed(fake_model, [n for n, g in fake_model.parts.items() if g.mesh_world is not None])
    rep = G.grasp_size(fake_model, Limits(), FX.FakeAssembly(), posed)
    assert not rep.ok and rep.results[0].name == "grasp_size" and "missing" in rep.results[0].note


def test_a_palm_route_that_turns_too_much_fails_tendon_wrap():
    """``tendon_wrap`` on a v1 route: e^(mu x the route's turns) against templates/materials.toml's
    capstan_factor_max (2.5) with mu of the cable (hardware.toml, 0.15). Hand calculation: four right angles
    (360 deg) give e^(0.15 x 2 pi) = 2.57 and fail; one (90 deg) gives 1.27."""
    zig = [[0, 0, 0], [0, 0, 10], [10, 0, 10], [10, 0, 0], [20, 0, 0], [20, 0, 10]]
    for pts, factor, ok in ((zig, math.exp(0.15 * 2 * math.pi), False), (zig[:3], math.exp(0.15 * math.pi / 2), True)):
        route = {"servo": "index", "points": pts, "fleet_angle_deg": 0.0, "fleet_limit_deg": 5.0}
        owner = geom(box_mesh((2, 2, 2), at=(0, 30, 0)), name="palm_lower", meta={"cable_routes": [route], "cable_diameter_mm": 0.5})
        rows = [r for r in cable_route_checks(_model([owner]), LIMITS).results if r.name == "tendon_wrap"]
        assert len(rows) == 1 and rows[0].ok is ok and rows[0].figure == pytest.approx(factor) and rows[0].limit == 2.5, rows
