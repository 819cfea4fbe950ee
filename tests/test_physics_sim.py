"""The per-user MuJoCo model and handcad simulate on the short protocol (paper and child sets)."""
from __future__ import annotations

import json
import shutil
from dataclasses import replace

import pytest

from handcad.design import schema as D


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
    assert set(doc["simulation"]["flexion_order"]) == {"index", "middle", "ring", "pinky"}
    assert doc["simulation"]["holding"][0]["object"] == "box_96.3_large"
    assert (folder / "sim" / "hand.xml").is_file()
    man = json.loads((folder / "manifest.json").read_text())
    assert check_files(folder, man).ok                        # handcad check's hashes still hold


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
