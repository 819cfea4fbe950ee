"""The per-user MuJoCo model and handcad simulate on the short protocol (paper and child sets)."""
from __future__ import annotations

import json
import shutil

import pytest


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("which", ["paper_set", "child_set"])
def test_model_compiles_and_matches_calibration(request, which, side):
    from handcad.physics import model as PM
    folder = request.getfixturevalue(which)
    sm = PM.build(folder, side)
    m = PM.compile_model(sm)
    assert m.nu == len([a for acts in sm.actuators.values() for a in acts])
    assert {"index", "middle", "ring_pinky", "thumb_flexion", "thumb_abduction"} == set(sm.actuators)
    exc = PM.excursions(sm, m)
    assert exc and all(abs(e["error"]) < 0.02 for e in exc.values()), exc


def test_the_child_sets_fingers_bend_their_base_first_in_simulation(child_set):
    """Fig. 7e in MuJoCo on the child's fingers: closing freely, each base reaches half its range before its
    distal joint a tenth (the paper set's is in the short protocol below)."""
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics.scene import Scene
    sm = PM.build(child_set)
    fo = SIM.flexion_order(sm, {"cylinder": Scene(sm, "cylinder")}, SIM.protocol(True))
    assert all(v["proximal_first"] and v["proximal_half_s"] < v["distal_tenth_s"] for v in fo.values()), fo


def test_an_unassisted_cylinder_stands_on_a_table_while_the_hand_closes(paper_set, monkeypatch):
    """Unassisted, the object stands on a table under gravity while the hand closes (as one the hand picks up),
    then the table goes and the hold is tested: the paper hand holds a 70 mm cylinder so, where it closed on it
    (it moves under 1 mm when let go). The thumb is placed at its preset first and closes on with the fingers
    0.5 s later (the paper's sequencing). The broken input, the thumb closing all the way alone first (this
    stop's earlier sequencing, here a preset of 1), knocks the cylinder off the table before the fingers come."""
    from handcad.core import templates
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics.predict import table_iv
    from handcad.physics.scene import AWAY_M, Scene
    sm = PM.build(paper_set)
    scenes = {s: Scene(sm, s) for s in ("cylinder", "box")}
    proto, obj = SIM.protocol(False), dict(table_iv()[0])
    res = SIM.trial(scenes, sm, obj, 70.0, 50.0, False, proto)
    sc = scenes["cylinder"]
    assert res["held"] and res["settle_mm"] < 1.0 and "thumb" in res["touching"], res
    assert list(sc.m.geom_pos[sc.m.geom("table").id]) == [AWAY_M] * 3 and not sc.m.opt.gravity.any()
    load = templates.load

    def thumb_all_the_way_first(name):
        t = load(name)
        if name == "grasps":
            t = {**t, "preset": {**t["preset"], obj["grasp"]: {**t["preset"][obj["grasp"]], "thumb_flexion": 1.0}}}
        return t
    monkeypatch.setattr(templates, "load", thumb_all_the_way_first)
    res = SIM.trial(scenes, sm, obj, 70.0, 50.0, False, proto)
    assert not res["held"] and res["settle_mm"] > 100.0, res


@pytest.mark.parametrize("side", ["right", "left"])
def test_the_table_lies_square_to_gravity_under_the_object(paper_set, side):
    """place_table turns the table square to gravity, its top face at the object's lowest point: the object
    stands on it (distance 0), nothing cuts into it. The broken state, last stop's: MuJoCo kept the table's
    compiled orientation (geom_sameframe: a geom compiled in its body's frame ignores a new geom_quat), so the
    table lay along gravity and cut 42 mm into the middle of an 80 mm cylinder, which was shot off at 5 m/s."""
    import mujoco
    import numpy as np
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics.mjcf import MM
    from handcad.physics.predict import table_iv
    from handcad.physics.scene import Scene, placement
    sm = PM.build(paper_set, side)
    sc, proto, obj = Scene(sm, "cylinder"), SIM.protocol(True), dict(table_iv()[0])
    for size in (80.0, 120.0):
        c, R, n = placement(sm.hand, obj, size)
        sc.set_object(SIM._dims(obj, size), 50.0)
        sc.set_pose(c, R)
        g = SIM._gravity(n, proto, sm.side)
        sc.place_table(g)
        k = sc.m.geom("table").id
        normal = sc.d.geom_xmat[k].reshape(3, 3)[:, 2]
        assert normal == pytest.approx(-g / np.linalg.norm(g), abs=1e-9)
        assert abs(mujoco.mj_geomDistance(sc.m, sc.d, sc.geom, k, 0.01, None)) < 0.05 * MM
        sc.remove_table()


def test_left_hand_is_the_mirror_image(paper_set):
    import mujoco
    from handcad.physics import model as PM
    right, left = (PM.compile_model(PM.build(paper_set, s)) for s in ("right", "left"))
    dr, dl = mujoco.MjData(right), mujoco.MjData(left)
    for m, d in ((right, dr), (left, dl)):
        d.qpos[m.joint("index_base").qposadr[0]] = 1.0
        mujoco.mj_forward(m, d)
    a, b = dr.xpos[right.body("index_link2").id], dl.xpos[left.body("index_link2").id]
    assert b == pytest.approx([-a[0], a[1], a[2]], abs=1e-9)


def test_simulate_short_protocol_writes_performance(paper_set, tmp_path):
    from handcad.check.run import check_files
    from handcad.physics import simulate as SIM
    folder = tmp_path / "paper"
    shutil.copytree(paper_set, folder)
    res, sm = SIM.run(folder, "right", quick=True, objects=["box_96.3_large"])
    SIM.write_results(folder, res, sm)
    doc = json.loads((folder / "performance.json").read_text())
    assert "prediction" in doc and doc["simulation"]["quick"] is True
    fo = doc["simulation"]["flexion_order"]
    assert set(fo) == {"index", "middle", "ring", "pinky"}
    assert all(v["proximal_first"] for v in fo.values()), fo      # Fig. 7e
    row = doc["simulation"]["holding"][0]
    assert row["object"] == "box_96.3_large" and row["settle_mm"] >= 0.0 and "thumb" in row["touching"]
    assert (folder / "sim" / "hand.xml").is_file()
    man = json.loads((folder / "manifest.json").read_text())
    assert check_files(folder, man).ok                        # handcad check's hashes still hold


def test_a_hold_reports_how_far_the_object_slid_when_let_go_and_what_touched_it(paper_set):
    """T.hold measures the slide between let-go and gravity (``settle_mm``) and what touched the object when
    gravity came on. Closed on, the large box is touched by the thumb and the fingers; the broken input, an
    object out of reach drifting at 20 mm/s, slides 20 mm/s x settle_s with nothing touching it, and falls."""
    import mujoco
    import numpy as np
    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics import trials as T
    from handcad.physics.predict import table_iv
    from handcad.physics.scene import Scene, placement
    sm = PM.build(paper_set)
    sc, proto = Scene(sm, "box"), SIM.protocol(True)
    obj = next(o for o in table_iv() if o["name"] == "box_96.3_large")
    c, R, n = placement(sm.hand, obj, obj["size_mm"])
    sc.set_object(SIM._dims(obj, obj["size_mm"]), 50.0)
    sc.set_pose(c, R)
    drv = T.Driver(sc, obj["grasp"], obj["digits"])
    T.close(sc, drv, True, proto)
    g = SIM._gravity(n, proto, sm.side)
    h = T.hold(sc, drv, g, proto)
    assert "thumb" in h.touching and len({"index", "middle", "ring", "pinky"} & set(h.touching)) >= 2, h
    mujoco.mj_resetData(sc.m, sc.d)
    sc.set_pose([0.0, -400.0, 0.0], np.eye(3))
    drv.start(sc.d)
    sc.d.qvel[sc.vadr:sc.vadr + 3] = [0.02, 0.0, 0.0]
    mujoco.mj_forward(sc.m, sc.d)
    h = T.hold(sc, drv, g, proto)
    assert h.settle_mm == pytest.approx(20.0 * proto["settle_s"], rel=0.02) and h.touching == [] and not h.held


def test_servo_and_pulley_change_the_simulated_grip(paper_set):
    from handcad.physics.figures import hand_figures
    from handcad.physics.model import read_folder
    from handcad.physics.simulate import squeeze_force_n
    design, man, cal = read_folder(paper_set)
    base = hand_figures(design, man["parts"], cal)
    weak = hand_figures(design, man["parts"], cal, cable_servo="es08ma2")
    big = hand_figures(design, man["parts"], cal)
    big.pulley_radius_mm = {k: 1.5 * v for k, v in big.pulley_radius_mm.items()}
    f0 = squeeze_force_n(paper_set, hand=base)
    assert f0 > 0
    assert squeeze_force_n(paper_set, hand=weak) < f0
    assert squeeze_force_n(paper_set, hand=big) < f0


@pytest.fixture(autouse=True)
def _mujoco_log_in_tmp(tmp_path, monkeypatch):
    """MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working folder: keep that in a temporary folder."""
    monkeypatch.chdir(tmp_path)


def test_a_diverging_simulation_is_caught_and_writes_no_log(tmp_path, monkeypatch):
    """MuJoCo resets a state gone to NaN/Inf and carries on from the start, which a trial would read as a result,
    and appends its warning to MUJOCO_LOG.TXT in the user's folder: step raises Diverged, Warnings counts it."""
    import mujoco

    from handcad.physics import trials as T
    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/><geom size="0.01"/></body>'
                                       '</worldbody></mujoco>')
    d = mujoco.MjData(m)
    T.step(m, d)                                       # a sound state steps
    before = mujoco.get_mju_user_warning()
    with T.Warnings() as w:
        d.qvel[:] = 1e200
        with pytest.raises(T.Diverged, match="diverged"):
            T.step(m, d)
    assert mujoco.get_mju_user_warning() is before
    assert list(w.counts.values()) == [1] and "QVEL" in next(iter(w.counts))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_trial_objects_start_clear_of_the_hand_and_seated_on_the_palm(paper_set):
    """The placement puts an object where the closed digits meet it; in the open pose the 128 mm cylinder was
    inside the ring and pinky hulls (10 mm) and was shot out when let go, and a power grasp's object floated
    40 mm in front of the palm, so the fingers squeezed it out: nothing round was held. close() now seats a
    power grasp's object on the palm and clears it of every hull by the protocol's clearance_mm."""
    import mujoco

    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM
    from handcad.physics import trials as T
    from handcad.physics.predict import table_iv
    from handcad.physics.scene import Scene, placement
    sm = PM.build(paper_set, "right")
    sc = Scene(sm, "cylinder")
    obj = table_iv()[0]
    proto = SIM.protocol(quick=True)
    clear = float(proto["clearance_mm"])
    c, R, _ = placement(sm.hand, obj, float(obj["size_mm"]))
    drv = T.Driver(sc, obj["grasp"], obj["digits"])

    def least_gap_mm():
        return 1e3 * sc.hand_contacts(margin_m=0.2)
    mujoco.mj_resetData(sc.m, sc.d)
    sc.set_object(SIM._dims(obj, float(obj["size_mm"])), 50.0)
    sc.set_pose(c, R)
    drv.start(sc.d)
    assert least_gap_mm() < -5.0                      # the broken input: the raw placement is inside a finger
    T.seat_on_palm(sc, clear)
    T.clear_start(sc, clear)
    assert least_gap_mm() >= clear - 0.1


def test_the_lateral_presets_thumb_gap_to_the_curled_index_is_measured(paper_set, monkeypatch):
    """Why no card is held in the lateral (key) grasp: with the preset's index curled to 0.9 its link 2 lies
    folded beside the thumb's path, which passes it about 1 mm clear (the hulls; paper set, both sides alike),
    so no card thinner than that is squeezed. The broken input: the index at 0.65, its link 2 across the thumb's
    path, which then runs into it (a negative gap: the finger stops the thumb)."""
    import copy

    from handcad.core import templates
    from handcad.physics import model as PM
    from handcad.physics.predict import table_iv
    from handcad.physics.scene import Scene, lateral_gap
    card = next(o for o in table_iv() if o["grasp"] == "lateral")
    gaps = {side: lateral_gap(Scene(PM.build(paper_set, side), "box"), card) for side in ("right", "left")}
    right = gaps["right"]
    assert right["finger"] == "index" and right["finger_share"] == 0.9
    assert 0.5 < right["least_gap_mm"] < 2.0, right
    assert gaps["left"]["least_gap_mm"] == pytest.approx(right["least_gap_mm"], abs=1e-3)
    load = templates.load
    grasps = copy.deepcopy(load("grasps"))
    grasps["preset"]["lateral"]["index"] = 0.65
    monkeypatch.setattr(templates, "load", lambda name: grasps if name == "grasps" else load(name))
    crossed = lateral_gap(Scene(PM.build(paper_set, "right"), "box"), card)
    assert crossed["finger_share"] == 0.65 and crossed["least_gap_mm"] < -5.0, crossed


def test_thumb_lead_sets_when_the_fingers_start(paper_set, tmp_path):
    """``handcad simulate --thumb-lead S``: the Driver starts the fingers S after the thumb (default grasps.toml's
    0.5 s, the servo driver's), the thumb is placed at its preset first and squeezes with the fingers; a value
    outside 0..5 s is refused before any work, naming the option and the range."""
    from clitools import one_error_line, run
    from handcad.core import templates
    from handcad.physics import model as PM
    from handcad.physics import trials as T
    from handcad.physics.scene import Scene
    sc = Scene(PM.build(paper_set), "cylinder")
    digits = ["index", "middle", "ring", "pinky", "thumb"]
    default_lead = float(templates.load("grasps")["timing"]["thumb_lead_s"])
    from handcad.control.motion import move_time_s
    thumb = sc.m.actuator("a_thumb").id
    for lead in (None, 0.0, 1.2):
        drv = T.Driver(sc, "large_diameter", digits, None if lead is None else {"thumb_lead_s": lead})
        want = default_lead if lead is None else lead
        for k, _, _, stages in drv.rows:
            if k == thumb:
                assert stages[0][0] == 0.0 and stages[0][2] < 1.0 and stages[-1][2] == 1.0      # placed, then on
                assert stages[-1][0] == pytest.approx(max(want, move_time_s(*stages[0][3:])))
            else:
                assert [st[0] for st in stages] == [want]
    folder = tmp_path / "set"
    for bad in ("-0.1", "6", "nan"):
        one_error_line(run("simulate", folder, "--thumb-lead", bad), 2, "--thumb-lead", "<= 5 s")
    assert not folder.exists()
