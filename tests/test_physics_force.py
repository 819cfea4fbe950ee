"""The force model (handcad.physics) against a hand calculation of one finger, and its direction under a
servo or pulley change."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from handcad.design import schema as D
from handcad.design.flexure import joint_stiffness
from handcad.physics import force as F
from handcad.physics.figures import Digit, Hand, Joint, hand_figures
from handcad.physics.servo import servo_figures


def _one_finger_hand(r=2.0, k1=11.17, k2=12.23, route=((0, 0, 0), (0, 0, 10), (0, 3, 20)), mu=0.15,
                     radius=7.2, torque_nmm=183.06):
    d = Digit("index", "index", np.eye(4), [Joint("base", 0.0, (0.0, 110.0), r, k1, 3.0),
                                            Joint("distal", 48.0, (0.0, 120.0), r, k2, 3.0)],
              [30.0], 0.0, 8.0, 0.35, "pla", np.asarray(route, float))
    sv = servo_figures({"s": {"voltage_v": [4.8, 6.0], "stall_torque_kgfcm_at_v": [1.8, 2.2],
                              "speed_s_per_60deg_at_v": [0.1, 0.08], "stall_torque_kgfcm": 1.8}}, "s", 5.0)
    sv = replace(sv, stall_torque_nmm=torque_nmm)
    return Hand(D.paper_design(), {"index": d}, {"index": sv}, {"index": radius}, {"index": None}, mu, False, None)


def test_flexure_stiffness_is_sum_of_layers():
    # 12 MPa TPU 2.76 x 1.2 mm and 4800 MPa PET 4.6 x 0.25 mm over 3 mm: (4.769 + 28.75) / 3 N mm/rad
    k = joint_stiffness([(12.0, 2.76, 1.2), (4800.0, 4.6, 0.25)], 3.0)
    assert k == pytest.approx((12 * 2.76 * 1.2 ** 3 / 12 + 4800 * 4.6 * 0.25 ** 3 / 12) / 3.0, rel=1e-12)
    assert k == pytest.approx(11.173, abs=1e-3)


def test_servo_figures_interpolate_the_datasheet():
    sv = servo_figures({"s": {"voltage_v": [4.8, 6.0], "stall_torque_kgfcm_at_v": [1.8, 2.2],
                              "speed_s_per_60deg_at_v": [0.10, 0.08], "stall_torque_kgfcm": 1.8}}, "s", 5.4)
    assert sv.stall_torque_nmm == pytest.approx(2.0 * 98.0665)        # halfway: 2.0 kgf cm
    assert sv.speed_deg_s == pytest.approx(60.0 / 0.09)


def test_one_finger_against_a_hand_calculation():
    """Index finger held at q = (30, 20) deg, servo at stall: tension, capstan, torques, tip force by hand."""
    hand = _one_finger_hand()
    d = hand.digits["index"]
    T0 = 183.06 / 7.2                                            # stall torque / pulley radius: 25.425 N
    wrap = math.atan2(3.0, 10.0)                                 # the route turns once, by atan(3/10)
    q1, q2 = math.radians(30.0), math.radians(20.0)
    T1 = T0 * math.exp(-0.15 * wrap)                             # tension reaching the base joint
    T2 = T0 * math.exp(-0.15 * (wrap + q1))                      # ... and the distal joint, after turning by q1
    tau1, tau2 = T1 * 2.0 - 11.17 * q1, T2 * 2.0 - 12.23 * q2    # N mm
    tip = tau2 / (30.0 - 4.0)                                    # pad normal force half a thickness short of the tip
    F2 = tau2 / 15.0                                             # power grasp: mid-link contacts
    F1 = (tau1 - F2 * (48.0 * math.cos(q2) + 15.0)) / 24.0
    assert F.stall_tension(hand, "index") == pytest.approx(T0)
    assert F.joint_torques(hand, d, [q1, q2], T0) == pytest.approx([tau1, tau2], rel=1e-9)
    assert F.tip_force_n(hand, d, [q1, q2], T0) == pytest.approx(tip, rel=1e-9)
    assert F.power_forces_n(hand, d, [q1, q2], T0) == pytest.approx((max(F1, 0.0), F2), rel=1e-9)
    assert tip == pytest.approx(1.5665, abs=1e-3)                # the figure itself: 40.73 N mm / 26 mm


def test_free_closing_and_flexion_order():
    """Closing freely each joint stops where T_j r_j = K_j q_j: with equal arms the softer joint leads."""
    soft_base = _one_finger_hand(k1=2.0, k2=12.0, route=((0, 0, 0), (0, 0, 10)), mu=0.0)
    q = F.free_pose(soft_base, soft_base.digits["index"], 5.0)
    assert q == pytest.approx([min(5.0 * 2 / 2.0, math.radians(110)), 5.0 * 2 / 12.0])
    assert F.flexion_order(soft_base, soft_base.digits["index"])["proximal_first"]
    stiff_base = _one_finger_hand(k1=11.17, k2=12.23, route=((0, 0, 0), (0, 0, 10)), mu=0.0)
    fo = F.flexion_order(stiff_base, stiff_base.digits["index"])
    assert not fo["proximal_first"]          # today's PET at both joints: K1/K2 0.91 > 0.218 (= (0.1*120)/(0.5*110))


def test_pulley_and_servo_change_the_force_the_right_way():
    q = [math.radians(30.0), math.radians(20.0)]
    base = _one_finger_hand()
    f0 = F.tip_force_n(base, base.digits["index"], q, F.stall_tension(base, "index"))
    big = _one_finger_hand(radius=9.0)
    weak = _one_finger_hand(torque_nmm=1.6 * 98.0665)
    assert F.tip_force_n(big, big.digits["index"], q, F.stall_tension(big, "index")) < f0
    assert F.tip_force_n(weak, weak.digits["index"], q, F.stall_tension(weak, "index")) < f0


def test_templates_servo_changes_the_prediction(paper_set):
    import json
    man = json.loads((paper_set / "manifest.json").read_text())
    cal = json.loads((paper_set / "calibration.json").read_text())
    from handcad.physics.predict import predict
    strong = predict(hand_figures(D.paper_design(), man["parts"], cal))
    weak = predict(hand_figures(D.paper_design(), man["parts"], cal, cable_servo="es08ma2"))
    big_pulley = [dict(p, meta=dict(p["meta"], radius_mm=p["meta"]["radius_mm"] * 1.5)) if p["family"] == "pulley"
                  else p for p in man["parts"]]
    slack = predict(hand_figures(D.paper_design(), big_pulley, cal))
    for other in (weak, slack):
        for a, b in zip(strong["holding"], other["holding"]):
            assert b["predicted_weight_g"] < a["predicted_weight_g"], a["object"]
    doc = json.loads((paper_set / "performance.json").read_text())
    assert {h["object"] for h in doc["prediction"]["holding"]} >= {"cylinder_128", "card_0.85", "marker_10.7"}
    assert (paper_set / "performance.png").is_file()
    assert "Performance" in (paper_set / "bom.md").read_text() and "Performance" in (paper_set / "checklist.html").read_text()


def test_the_paper_sets_fingers_bend_their_base_first_in_the_force_model(paper_set):
    """Fig. 7e from the set's own parts: the strip thinned at the base joint and the PET relieved make K_base /
    K_distal 0.15 (< 0.284 with the cable 2.6 mm out at the base joint and 2.0 mm at the distal one), so closing
    freely each finger's base reaches half its range at less tension than the distal joint needs for a tenth of
    its own."""
    import json
    doc = json.loads((paper_set / "performance.json").read_text())
    for f in ("index", "middle", "ring", "pinky"):
        fo = doc["prediction"]["digits"][f]["flexion_order"]
        assert fo["proximal_first"] and fo["stiffness_ratio_base_over_distal"] == pytest.approx(0.15, abs=0.005), f
        assert fo["tension_proximal_half_n"] < 0.5 * fo["tension_distal_tenth_n"], f
