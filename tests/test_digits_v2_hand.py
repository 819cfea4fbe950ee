"""The v2 digits in a hand (``PartParams(digits_version=2)``, ``handcad export --digits 2``), the paper design:
the set passes every check but the named gaps (the palm's own: issue 13/14); each finger's link 0 stands in its
socket of ``palm_upper`` and is held there by two screws into the socket's back wall, measured on the solids
(thread engagement, tip clearance, the wall left beyond the pilot); a driver reaches every head from the palmar
side along the screw's axis; link 0 slides into its socket. Broken inputs first: a socket without pilots, a socket
closed on the palmar side, the base joint as stiff as before (notch 0.5)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from digits_measure import manifold, measure_screw, solid_runs
from handcad.design import schema as dz
from handcad.design.profile import FINGERS
from handcad.parts.geometry import box, cut, cylinder, fuse, transform
from handcad.parts.params import PartParams

pytestmark = pytest.mark.slow
DRIVER_REACH_MM = 30.0       # a screwdriver's shaft along the axis from the head, clear of every part


def _palm_screws(parts, finger):
    p = parts[f"{finger}_link0_palmar"]
    return [r for r in p.meta["fastenings"] if r["kind"] == "screw" and r["screw"]["into"] == "palm_back"]


def _mans(parts, finger, palm_upper):
    mans = {n: manifold(parts[f"{finger}_{k}"].shape) for k, n in
            (("link0_palmar", f"{finger}_link0_palmar"), ("link0_dorsal", f"{finger}_link0_dorsal"),
             ("flexure", f"{finger}_flexure"), ("pet", f"{finger}_pet"))}
    mans["palm_back"] = manifold(palm_upper)
    return mans


def _stack_ok(rec, m):
    s = rec["screw"]
    return (m["engagement"] >= s["engagement_min_mm"] - 0.05 and m["tip_clearance"] >= s["tip_clearance_min_mm"] - 0.05
            and m["floor"] >= s["floor_min_mm"] - 0.05)


def _driver_clear(seat, axis, mans, skip=()):
    """Nothing but the screw's own clearance parts on the line from the head out palmar (DRIVER_REACH_MM)."""
    seat, axis = np.asarray(seat, float), np.asarray(axis, float)
    for n, m in mans.items():
        if n in skip:
            continue
        for a, b in solid_runs(m, seat, axis, reach=DRIVER_REACH_MM + 5.0):
            if b > -DRIVER_REACH_MM and a < -0.05:        # solid behind the head, towards the driver
                return False
    return True


@pytest.fixture(scope="module")
def v2_set(v2_paper_set):
    """The paper design with the v2 digits: (design, {name: Part}, the exported folder), the run's (conftest)."""
    return v2_paper_set


@pytest.fixture(scope="module")
def paper(v2_set):
    design, parts, _ = v2_set
    return design, parts, manifold(parts["palm_upper"].shape)


# the v2 sets carry an assembly record: the gaps its own checks still find (templates/gaps.toml, record = true)
OPEN_CHECKS = {"overhang", "snap", "retention", "tendon_route", "bend_radius", "bend_support", "tendon_excursion"}


def test_the_v2_paper_set_passes_every_check_but_the_palms_named_gaps(v2_set):
    _, parts, out = v2_set
    checks = json.loads((out / "manifest.json").read_text())["checks"]
    assert checks["n_failed"] == 0
    assert {r["name"] for r in checks["checks"] if r.get("gap")} <= OPEN_CHECKS
    rows = {(r["name"], tuple(r["parts"])): r for r in checks["checks"]}
    assert rows[("assembly_steps", ())]["ok"] and rows[("assembly_names", ())]["ok"]    # every part in one step
    for f in FINGERS:       # the base joint bends first: notched strip, PET rails (issue 13's items 6)
        assert rows[("base_bends_first", (f,))]["ok"] and rows[("stiffness_ratio", (f,))]["figure"] <= 0.6
    tl = [r for r in checks["checks"] if r["name"] == "tendon_length_abduction"]
    assert tl and all(r["ok"] and r["figure"] <= 0.3 for r in tl)      # the cable down the abduction axis
    assert all(p.meta.get("version") == 2 for n, p in parts.items() if n.startswith(("index_", "thumb_link")))


def test_a_base_joint_notched_as_before_would_not_bend_first():
    """Broken input: the strip notched to half its width at the base (the first v2 figure): K_base / K_distal
    above the statics bound 0.218 x r_base / r_distal (equal arms), as the export's base_bends_first measured."""
    from handcad.check.limits import BASE_FIRST_FRACTION, DISTAL_LATER_FRACTION
    from handcad.parts.digits.joints import joint_figures
    from handcad.parts.digits.params import DigitParams
    from handcad.parts.digits.plan import finger_plan
    from handcad.core.catalogue import load_hardware
    d = dz.paper_design()
    jr = d.joint_ranges
    bound = (DISTAL_LATER_FRACTION * (jr.finger_distal[1] - jr.finger_distal[0])) / (
        BASE_FIRST_FRACTION * (jr.finger_proximal[1] - jr.finger_proximal[0]))

    def ratio(dp):
        lay = finger_plan(d, "index", PartParams(), load_hardware(), dp)
        k = {n: joint_figures(lay.sec, dp, j)["stiffness_n_mm_per_rad"] for n, j in lay.joints.items()}
        return k["base"] / k["distal"]
    assert ratio(DigitParams()) < bound < ratio(DigitParams().with_(base_notch_ratio=0.5))


@pytest.mark.parametrize("finger", FINGERS)
def test_each_finger_is_screwed_into_its_socket(paper, finger):
    design, parts, palm = paper
    recs = _palm_screws(parts, finger)
    assert len(recs) == 2
    mans = _mans(parts, finger, parts["palm_upper"].shape)
    for rec in recs:
        m = measure_screw(rec, mans)
        s = rec["screw"]
        assert _stack_ok(rec, m), (rec["id"], m, s["engagement_min_mm"], s["tip_clearance_min_mm"], s["floor_min_mm"])


def test_a_socket_without_its_pilots_is_refused(paper):
    """Broken input: the pilots filled (the palm as if drawn without them): the screw's tip meets the wall's
    face (its tip clearance below the rule)."""
    design, parts, _ = paper
    finger = "index"
    plugs = [cylinder(r["screw"]["pilot_d_mm"] / 2 + 0.05, np.asarray(r["screw"]["seat"]),
                      np.asarray(r["screw"]["seat"]) + 20.0 * np.asarray(r["screw"]["axis"])) for r in _palm_screws(parts, finger)]
    link0 = [parts[f"{finger}_link0_{h}"].shape for h in ("palmar", "dorsal")]
    solid = cut(fuse(parts["palm_upper"].shape, *plugs), *link0)
    mans = _mans(parts, finger, solid)
    assert not any(_stack_ok(r, measure_screw(r, mans)) for r in _palm_screws(parts, finger))


def test_a_driver_reaches_every_palm_screw(paper):
    design, parts, _ = paper
    others = {n: manifold(p.shape) for n, p in parts.items()
              if p.body == "palm" or n.startswith("thumb") or n.endswith(("link1_palmar", "link1_pad"))}
    for f in FINGERS:
        own = {f"{f}_link0_palmar", f"{f}_link0_dorsal", f"{f}_flexure", f"{f}_pet"}
        for rec in _palm_screws(parts, f):
            s = rec["screw"]
            assert _driver_clear(s["seat"], s["axis"], others, skip=own), rec["id"]


def test_a_socket_closed_on_the_palmar_side_blocks_the_driver(paper):
    """Broken input: a 2 mm wall across the socket's palmar opening, joining its side walls."""
    from handcad.parts.digits import finger_interface
    design, parts, _ = paper
    face = finger_interface(design, "index")
    (x0, y0, z0), (x1, _, z1) = face["socket_box"]
    w, c = PartParams().palm_wall, face["socket_clearance_mm"]
    wall = transform(box(x0 - w, x1 + w, y0 - 2.0, y0 + c + 0.5, z0, z1), np.asarray(face["frame"], float))
    blocked = {"palm_upper": manifold(fuse(parts["palm_upper"].shape, wall))}
    for rec in _palm_screws(parts, "index"):
        assert not _driver_clear(rec["screw"]["seat"], rec["screw"]["axis"], blocked)


@pytest.mark.parametrize("finger", FINGERS)
def test_link0_slides_into_its_socket(paper, finger):
    """Link 0 and its socket: no overlap, and the closest approach within the printers' slide fit; the socket is
    open above (link 0 goes in from above: nothing of the palm over its box)."""
    from handcad.parts.digits import finger_interface
    design, parts, palm = paper
    face = finger_interface(design, finger)
    c = face["socket_clearance_mm"]
    for h in ("palmar", "dorsal"):
        m = manifold(parts[f"{finger}_link0_{h}"].shape)
        assert (m ^ palm).volume() < 1e-3
        assert m.min_gap(palm, 1.0) <= c + 0.02
    T = np.asarray(face["frame"], float)
    (x0, y0, _), (x1, y1, z1) = face["socket_box"]
    above = manifold(transform(box(x0 + 0.01, x1 - 0.01, y0 + 0.01, y1 - 0.01, z1, z1 + 40.0), T))
    assert (above ^ palm).volume() < 1e-3


def test_the_thumbs_link2_splits_into_convex_pieces_for_the_simulation(paper):
    """physics.meshes._split cuts link 2 (bent at theta_4t) on its recorded miter plane into the pieces MuJoCo's
    convex hulls are taken of (manifold3d's split: no networkx); their volumes sum to the part's."""
    from handcad.parts.tessellate import tessellate
    from handcad.physics.meshes import _split
    _, parts, _ = paper
    for n in ("thumb_link2_palmar", "thumb_link2_dorsal"):
        mesh = tessellate(parts[n].shape)
        pieces = _split(mesh, parts[n].meta["convex_split"])
        assert len(pieces) == 2 and all(p.is_watertight for p in pieces)
        assert sum(p.volume for p in pieces) == pytest.approx(mesh.volume, rel=1e-3)


def test_export_refuses_an_unknown_digits_version_before_any_work(tmp_path):
    from clitools import one_error_line, run
    out = tmp_path / "x"
    r = run("export", "--params", "paper", "--digits", "3", "--out", out)
    line = one_error_line(r, 2, "--digits", "3", "<= 2")
    assert line and not out.exists()
    from handcad.core.errors import InputError
    with pytest.raises(InputError, match="params.digits_version"):
        PartParams(digits_version=3).check()


def test_the_v2_fingers_bend_their_base_first_in_simulation(v2_set):
    """Fig. 7e in MuJoCo on the v2 fingers (the model from the v2 parts: their flexure records, the 4.7 mm arm
    at both joints): closing freely, each base reaches half its range before its distal joint a tenth. With the
    strip notched to 0.2 (K ratio 0.197, inside the statics bound 0.218) the simulated distal joint got there
    first; 0.15 (0.159) leaves the margin the links' inertia takes."""
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics.scene import Scene
    _, _, out = v2_set
    sm = PM.build(out)
    fo = SIM.flexion_order(sm, {"cylinder": Scene(sm, "cylinder")}, SIM.protocol(True))
    assert set(fo) == set(FINGERS)
    assert all(v["proximal_first"] and v["proximal_half_s"] < v["distal_tenth_s"] for v in fo.values()), fo


def test_the_thumbs_root_bend_keeps_its_wall_under_the_palmar_face(adult_design, monkeypatch):
    """The cable's bend from the abduction axis into the metacarpal comes onto the channel's line from the
    palmar side, so past the chimney fin it runs closer under the palmar face than the channel: the plan moves
    the channel in until that wall is digits.wall (+ margin). Broken input: the channel left where the section
    puts it (paper and adult: about 0.6 mm; the export measured 0.72 mm on the adult's metacarpal)."""
    import math

    import handcad.parts.digits.thumbplan as TP
    from handcad.core.catalogue import load_hardware
    from handcad.parts.digits.params import DigitParams
    dp, hw = DigitParams(), load_hardware()
    for d in (dz.paper_design(), adult_design):
        assert TP.root_wall(TP.thumb_plan(d, PartParams(), hw, dp)) >= dp.wall + TP.ROOT_WALL_MARGIN_MM - 1e-6
    monkeypatch.setattr(TP, "ROOT_WALL_MARGIN_MM", -math.inf)
    for d in (dz.paper_design(), adult_design):
        assert TP.root_wall(TP.thumb_plan(d, PartParams(), hw, dp)) < dp.wall


def test_the_adult_set_builds_with_the_v2_digits(adult_design, tmp_path):
    """The adult profile (seed 0, as make parts) with --digits 2: every check passes but the palm's named gaps
    (its wrist bay's overhangs too, and the leads' way out of the packed bay: the adult's cable servos are in
    the bay); the bay and every servo mount are screwed on."""
    from handcad.export.folder import export_set
    from handcad.parts import build_parts
    parts = build_parts(adult_design, PartParams(digits_version=2))
    m = export_set(adult_design, tmp_path / "adult", parts=parts, step=False)
    checks = m["checks"]
    assert checks["n_failed"] == 0
    bay = {"wire_exit", "wire_exits_reach", "tool_access", "palm_width", "palm_thickness", "hand_length"}
    assert {r["name"] for r in checks["checks"] if r.get("gap")} <= OPEN_CHECKS | bay
    rows = {(r["name"], tuple(r["parts"])): r for r in checks["checks"]}
    assert all(rows[("base_bends_first", (f,))]["ok"] for f in FINGERS)
    assert all(r["figure"] <= 0.3 for r in checks["checks"] if r["name"] == "tendon_length_abduction")
    # the wrist bay is screwed to the palm (the base plate's screws into its 8 mm top flange) and each mount to
    # the bay's wall: only the pinky's pad and the thumb (its hub screws out of a driver's reach) stay unheld
    bay_screws = [r for r in checks["checks"] if r["parts"] and str(r["parts"][0]).startswith("wrist_bay_s")]
    assert bay_screws and all(r["ok"] for r in bay_screws)
    (ret,) = [r for r in checks["checks"] if r["name"] == "retention" and r["figure"] is not None]
    assert {p for p in ret["parts"] if not p.startswith("thumb_")} == {"pinky_link2_pad"}


def test_the_exports_screw_checks_measure_every_v2_screw_and_refuse_broken_ones(v2_set):
    """Without an assembly record, the export still measures every screw the v2 parts record (check.partscrews):
    all pass on the v2 paper set. Broken inputs: the abduction horn drawn solid (no moulded holes: the hub's screws
    bottom out in it) and the tension screw recorded as tapped into its block (it passes through: the block is a
    travelling nut, its tail leaves the block)."""
    import dataclasses

    import manifold3d

    from handcad.check.limits import Limits
    from handcad.check.model import load_model, read_manifest
    from handcad.check.partscrews import parts_screw_checks
    _, _, out = v2_set
    model = load_model(out, read_manifest(out))
    limits = Limits.for_printer(model.printer)
    rep = parts_screw_checks(model, limits)
    rows = [r for r in rep.results if r.name.startswith("screw_")]
    n_screws = len({r.parts[0] for r in rows})
    assert n_screws == 4 * 7 + 9 + 5 * 2 and rep.ok, [r for r in rep.results if not r.ok]   # per finger 7, thumb 9, mount 2
    # the horn solid: fill its holes
    g = model.parts["servo_thumb_abduction"]
    lo, hi = np.asarray(g.mesh_world.bounds[0]), np.asarray(g.mesh_world.bounds[1])
    solid = manifold3d.Manifold.cube(tuple(float(v) for v in hi - lo)).translate(tuple(float(v) for v in lo))
    broken = dataclasses.replace(model, parts=dict(model.parts, servo_thumb_abduction=dataclasses.replace(g, _man=solid)))
    bad = [r for r in parts_screw_checks(broken, limits).results if not r.ok]
    assert {r.parts[0] for r in bad} == {"thumb_horn_s1", "thumb_horn_s2"}
    # the tension screw as a tapped hole
    blk = model.parts["index_tension_block"]
    owner = next(n for n, p in model.parts.items()
                 if any(f.get("id") == "index_tension_block_screw" for f in p.meta.get("fastenings") or []))
    recs = [dict(f, screw=dict(f["screw"], rule="tap")) if f.get("id") == "index_tension_block_screw" else f
            for f in model.parts[owner].meta["fastenings"]]
    g2 = dataclasses.replace(model.parts[owner], meta=dict(model.parts[owner].meta, fastenings=recs))
    broken = dataclasses.replace(model, parts=dict(model.parts, **{owner: g2}))
    bad = [r for r in parts_screw_checks(broken, limits).results if not r.ok]
    assert blk is not None and [(r.name, r.parts[0]) for r in bad] == [("screw_floor", "index_tension_block_screw")]


def test_tendon_excursion_measures_the_line_closing_takes_against_the_pulley(v2_set):
    """Every tendon of the record gets a ``tendon_excursion`` row: the line closing takes (the routed path at the
    open pose less at the closed one) against what the pulley winds in over the commanded travel. The thumb's
    fits (8.0 of 8.3 mm); the fingers' bowstring across their joints' wedge gaps and need 22.0 mm of the 18.9
    (an open gap, issue 13). Broken input: the thumb's pulley commanded half its travel fails."""
    import dataclasses

    from handcad.check.limits import Limits
    from handcad.check.model import load_model, read_manifest
    from handcad.check.record import read_assembly
    from handcad.check.tendons import excursion_check
    from handcad.design import poses
    _, _, out = v2_set
    manifest = read_manifest(out)
    model = load_model(out, manifest)
    rows = {tuple(r["parts"]): r for r in manifest["checks"]["checks"] if r["name"] == "tendon_excursion"}
    assert set(rows) == {("index", "pulley_index"), ("middle", "pulley_middle"), ("ring", "pulley_ring_pinky"),
                         ("pinky", "pulley_ring_pinky"), ("thumb", "pulley_thumb_flexion")}
    assert rows[("thumb", "pulley_thumb_flexion")]["ok"]
    assert all(not r["ok"] and r.get("gap") and r["figure"] > r["limit"] for k, r in rows.items() if k[0] != "thumb")
    thumb = next(t for t in read_assembly(manifest["assembly"]).tendons if t.id == "thumb")
    pul = model.parts["pulley_thumb_flexion"]
    meta = dict(pul.meta, travel_used_deg=pul.meta["travel_used_deg"] / 2)
    model.parts["pulley_thumb_flexion"] = dataclasses.replace(pul, meta=meta)
    (row,) = excursion_check(thumb, model, Limits(), poses).results
    assert not row.ok and row.figure > row.limit


def test_a_tension_block_is_captive_only_on_its_screw(v2_set):
    """The tension block slides in a slot open to the palmar face: its screw (``held_by``) holds it. The captive
    check sweeps the block out in quarter steps of its extent with the screw's shank in the cage: it passes; the
    same block without its screw comes out palmar (broken input: what the check said before it knew the screw)."""
    from handcad.check import fastening as FA
    from handcad.check.limits import Limits
    from handcad.check.model import load_model, read_manifest
    from handcad.check.record import read_assembly
    _, _, out = v2_set
    manifest = read_manifest(out)
    model = load_model(out, manifest)
    rec = read_assembly(manifest["assembly"])
    screws = {f.id: f.screw for f in rec.fastenings if f.kind == "screw"}
    f = next(f for f in rec.fastenings if f.id == "middle_tension_block_slot")
    (held,) = FA.captive_check(f, model, Limits(), screws[f.captive["held_by"]]).results
    (free,) = FA.captive_check(f, model, Limits(), None).results
    assert held.ok and not free.ok and "-y" in free.note
