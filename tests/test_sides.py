"""Left and right hands: a left hand's set is the right one's mirror image x -> -x (handcad.core.frames), with
every check passing on it, its servos turning the other way, and the same design numbers."""
from __future__ import annotations

import json

import numpy as np
import pytest

from handcad.core.errors import InputError
from handcad.core.mesh import read_stl, transformed
from handcad.design import schema as D


def test_side_is_in_the_design_file_default_right_and_checked():
    d = D.paper_design()
    assert d.side == "right" and json.loads(D.dumps(d))["side"] == "right"
    left = D.loads(D.dumps(d.with_(side="left")))
    assert left.side == "left" and left.with_(side="right") == d
    data = json.loads(D.dumps(d))
    del data["side"]                                    # a file from before handed designs: a right hand
    assert D.from_dict(data).side == "right"
    data["side"] = "up"
    with pytest.raises(InputError, match=r"side = 'up': must be one of right, left"):
        D.from_dict(data)


def test_batch_rows_take_a_left_hand(tmp_path):
    from handcad.batch.rows import read_rows
    p = tmp_path / "hands.csv"
    p.write_text("name,hand_length_mm,hand_breadth_mm,side\nann,180,80,left\nbob,180,80,middle\n")
    ann, bob = read_rows(p)
    assert ann.inputs["side"] == "left" and not ann.error
    assert bob.inputs is None and "side = 'middle': must be one of right, left" in bob.error


def test_optimize_refuses_a_bad_side():
    from handcad.design.profile import load_profile
    from handcad.optimize.run import optimize
    with pytest.raises(InputError, match="side = 'centre'"):
        optimize(load_profile("child"), side="centre")


@pytest.fixture(scope="module")
def child_left(tmp_path_factory, child_optimized):
    """The child design (as child_set) exported as a left hand."""
    from handcad.export.folder import export_set
    from handcad.export.writers import DEFAULT_WRITERS
    out = tmp_path_factory.mktemp("sides") / "child_left"
    export_set(child_optimized.with_(side="left"), out, writers=DEFAULT_WRITERS)   # refuses a failed check
    return out


def _manifest(folder):
    return json.loads((folder / "manifest.json").read_text())


def _file_world(folder, entry):
    """A printed part's STL back at the open pose in the files' own world (not mirrored back)."""
    return transformed(read_stl(folder / entry["file"]), np.linalg.inv(np.asarray(entry["print_transform"])))


def test_left_set_passes_every_check_and_is_the_mirror_of_the_right(child_set, child_left):
    mr, ml = _manifest(child_set), _manifest(child_left)
    assert ml["side"] == "left" and mr["side"] == "right"
    assert ml["checks"]["ok"] and ml["checks"]["n_failed"] == 0
    assert ml["checks"]["n_checks"] == mr["checks"]["n_checks"]
    assert [c["name"] for c in ml["checks"]["checks"]] == [c["name"] for c in mr["checks"]["checks"]]
    right = {e["name"]: e for e in mr["parts"]}
    left = {e["name"]: e for e in ml["parts"]}
    assert set(left) == set(right)
    printed = [n for n, e in right.items() if e["file"]]
    assert len(printed) > 10
    for n in printed:
        a, b = _file_world(child_set, right[n]), _file_world(child_left, left[n])
        assert b.volume == pytest.approx(a.volume, rel=1e-3), n
        lo, hi = a.bounds
        assert b.bounds == pytest.approx(np.array([[-hi[0], lo[1], lo[2]], [-lo[0], hi[1], hi[2]]]), abs=1e-4), n
        assert b.is_volume, n
        pb = read_stl(child_left / left[n]["file"])     # printed the mirrored way: on the bed, same height
        assert pb.bounds[0][2] == pytest.approx(0.0, abs=1e-6)
        assert pb.bounds[1][2] == pytest.approx(read_stl(child_set / right[n]["file"]).bounds[1][2], abs=1e-4)
    for n, e in right.items():                         # flat PET sheets: the same sheet turned over
        for f in e.get("outline_files", ()):
            assert (child_left / f).read_bytes() == (child_set / f).read_bytes()


def test_a_left_hands_servos_turn_the_other_way(child_set, child_left):
    cr = json.loads((child_set / "calibration.json").read_text())["servos"]
    cl = json.loads((child_left / "calibration.json").read_text())["servos"]
    assert set(cr) == set(cl) == {"index", "middle", "ring_pinky", "thumb_flexion", "thumb_abduction"}
    for s in cr:
        assert cl[s]["direction"] == -cr[s]["direction"], s
        assert cl[s]["open"]["angle_deg"] == cr[s]["open"]["angle_deg"]
        assert cl[s]["closed"]["angle_deg"] == cr[s]["closed"]["angle_deg"]
        assert cl[s]["open"]["pulse_us"] != cr[s]["open"]["pulse_us"]
        # the right hand closes with a rising pulse (cable_direction 1), the left one with a falling one
        assert (cl[s]["closed"]["pulse_us"] - cl[s]["open"]["pulse_us"]) * \
            (cr[s]["closed"]["pulse_us"] - cr[s]["open"]["pulse_us"]) < 0, s


def test_handcad_check_reads_a_left_set_in_the_right_hands_frame(child_set, child_left):
    from handcad.check.model import load_model, read_manifest
    r = load_model(child_set, read_manifest(child_set))
    left = load_model(child_left, read_manifest(child_left))
    for n, g in r.parts.items():
        assert left.parts[n].mesh_world.bounds == pytest.approx(g.mesh_world.bounds, abs=1e-4), n
        assert np.allclose(left.parts[n].print_transform, g.print_transform, atol=1e-9), n


def test_the_left_sets_simulation_model_is_the_mirrored_right_one(child_set, child_left):
    from handcad.physics import model as PM
    built, mirrored = PM.build(child_left), PM.build(child_set, "left")
    assert built.side == mirrored.side == "left"
    assert built.xml == mirrored.xml
    assert built.assets.keys() == mirrored.assets.keys()
    m = PM.compile_model(built)
    exc = PM.excursions(built, m)
    assert exc and all(abs(e["error"]) < 0.02 for e in exc.values()), exc


def test_a_bad_side_is_refused_at_once_by_the_commands(tmp_path):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from clitools import one_error_line, run
    data = json.loads(D.dumps(D.paper_design()))
    data["side"] = "both"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    one_error_line(run("export", "--params", bad, "--out", tmp_path / "out"), 2, "side = 'both'", "right, left")
    assert not (tmp_path / "out").exists()
    r = run("optimize", "--user", "child", "--side", "both", "-o", tmp_path / "o.json")
    assert r.returncode == 2 and "--side: invalid choice: 'both'" in r.stderr
    assert not (tmp_path / "o.json").exists()


def test_the_left_sets_step_is_the_mirror_of_the_right(child_set, child_left):
    import cadquery as cq
    bb = {n: cq.importers.importStep(str(f / "hand.step")).val().BoundingBox() for n, f in
          (("r", child_set), ("l", child_left))}
    r, l_ = bb["r"], bb["l"]
    assert (l_.xmin, l_.xmax) == (pytest.approx(-r.xmax, abs=1e-3), pytest.approx(-r.xmin, abs=1e-3))
    assert (l_.ymin, l_.ymax, l_.zmin, l_.zmax) == pytest.approx((r.ymin, r.ymax, r.zmin, r.zmax), abs=1e-3)


def test_simulating_the_other_side_keeps_the_folders_own_results(child_left, tmp_path):
    import shutil
    from handcad.check.integrity import check_files
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    folder = tmp_path / "set"
    shutil.copytree(child_left, folder)
    before = (folder / "performance.json").read_bytes()
    sm = PM.build(folder, "right")                      # a left set's mirror image: a right hand
    SIM.write_results(folder, {"stand-in": True}, sm)
    assert (folder / "performance.json").read_bytes() == before
    assert json.loads((folder / "sim/right/performance.json").read_text())["simulation"] == {"stand-in": True}
    assert (folder / "sim/right/hand.xml").is_file() and not (folder / "sim/hand.xml").exists()
    assert check_files(folder, json.loads((folder / "manifest.json").read_text())).ok


def test_make_parts_reuses_a_left_design_for_the_left_and_not_for_the_right(tmp_path, monkeypatch):
    from handcad.optimize import run as R
    made = []
    monkeypatch.setattr(R, "optimize", lambda prof, **kw: made.append(kw["side"]) or "optimized")
    d = D.loads(D.dumps(D.paper_design())).with_(side="left")
    prof = R.resolve_profile("adult")
    d = d.with_(name="adult", profile=D.profile_ref(prof), optimizer={"seed": 0})
    monkeypatch.setattr(R, "load_design", lambda path: d)
    (tmp_path / "opt.json").write_text(D.dumps(d))
    notes = []
    assert R.design_for_user("adult", 0, False, tmp_path, note=notes.append, side="left") is d
    assert R.design_for_user("adult", 0, False, tmp_path, note=notes.append, side="right") == "optimized"
    assert made == ["right"] and "side left" in notes[0] and "side right" in notes[0]
