"""The force model's predictions for one hand (performance.json's "prediction"): force against closure
per digit, pinch, lateral and power-grasp forces, flexion order and the holding weight of every object of
the paper's Table IV (see :mod:`handcad.physics.force` for the model)."""
from __future__ import annotations

import math

import numpy as np

from handcad.core import templates
from handcad.physics import force as F
from handcad.physics.figures import DIGITS, Hand, digit_wrap_rad, tension_n

FINGERS4 = ("index", "middle", "ring", "pinky")


def table_iv() -> list[dict]:
    return list(templates.load("grasp_tests")["object"])


def _curve(hand: Hand, digit: str, path: dict) -> dict:
    d = hand.digits[digit]
    T = F.stall_tension(hand, digit)
    closure = [float(np.degrees(q.sum())) for q in path["q"]]
    tip = [F.tip_force_n(hand, d, q, T) for q in path["q"]]
    power = [sum(F.power_forces_n(hand, d, q, T)) for q in path["q"]]
    return {"servo_share": [round(float(s), 4) for s in path["s"]], "closure_deg": closure, "tip_force_n": tip,
            "power_force_n": power}


def _digit_force(hand, paths, digit, s, kind):
    d = hand.digits[digit]
    q = F.pose_at(paths[digit], s)
    T = F.stall_tension(hand, digit)
    if kind == "power":
        return float(sum(F.power_forces_n(hand, d, q, T))), q
    return F.tip_force_n(hand, d, q, T), q


def holding(hand: Hand, paths: dict, obj: dict) -> dict:
    """The predicted holding weight (g) of one Table IV object and how it was reached."""
    kind = F.GRASP_KIND[obj["grasp"]]
    abd = F.preset_abduction(hand, obj["grasp"])
    size = float(obj["size_mm"])
    fingers = [f for f in obj["digits"] if f != "thumb"]
    mu = min(hand.digits[dg].pad_mu for dg in obj["digits"])
    per, too_large = {}, []
    if kind == "lateral":
        s_t = float(templates.load("grasps")["preset"][obj["grasp"]]["thumb_flexion"])
        n_t, _ = _digit_force(hand, paths, "thumb", s_t, "precision")
        per["thumb"] = {"closure": s_t, "force_n": n_t}
        squeeze = 2.0 * n_t
    else:
        s_by, s_th = {}, []
        for f in fingers:
            c = F.contact_closure(hand, paths, f, size, abd)
            if c is None:
                too_large.append(f)
                continue
            s_by[f] = c[0]
            s_th.append(c[1])
            n, q = _digit_force(hand, paths, f, c[0], kind)
            per[f] = {"closure": c[0], "force_n": n, "q_deg": np.degrees(q).tolist()}
        s_t = max(s_th) if s_th else 0.0
        n_t, _ = _digit_force(hand, paths, "thumb", s_t, kind)
        per["thumb"] = {"closure": s_t, "force_n": n_t}
        n_f = sum(per[f]["force_n"] for f in s_by)
        squeeze = 2.0 * (n_f + n_t) if kind == "power" else 2.0 * min(n_t, n_f)
    w = mu * squeeze / F.G * 1000.0 if not too_large or per.get("thumb") and len(too_large) < len(fingers) else 0.0
    return {"object": obj["name"], "shape": obj["shape"], "size_mm": size, "grasp": obj["grasp"], "kind": kind,
            "paper_weight_g": float(obj["paper_weight_g"]), "predicted_weight_g": w, "mu": mu,
            "normal_force_sum_n": squeeze, "digits": per, "too_large_for": too_large,
            "ratio_to_paper": w / float(obj["paper_weight_g"])}


def _pinches(hand: Hand, paths: dict) -> dict:
    """Pinch (thumb-index, thumb-middle), lateral and power-grasp forces at the servos' stall."""
    out = {}
    for f, name in (("index", "pinch_thumb_index_n"), ("middle", "pinch_thumb_middle_n")):
        abd = F.preset_abduction(hand, "pinch")
        c = F.contact_closure(hand, paths, f, 0.0, abd) or (1.0, 1.0)
        ff, _ = _digit_force(hand, paths, f, c[0], "precision")
        ft, _ = _digit_force(hand, paths, "thumb", c[1], "precision")
        out[name] = min(ff, ft)
    s_t = float(templates.load("grasps")["preset"]["lateral"]["thumb_flexion"])
    out["lateral_key_n"] = _digit_force(hand, paths, "thumb", s_t, "precision")[0]
    out["power_grasp_n"] = sum(_digit_force(hand, paths, f, 0.5, "power")[0] for f in (*FINGERS4, "thumb"))
    out["note"] = ("pinch: the weaker of thumb and finger tip force where their pads meet; lateral: the thumb "
                   "pad at the lateral preset's flexion; power: every digit's mid-link forces at half closure")
    return out


def predict(hand: Hand) -> dict:
    """The force model's whole prediction for a hand (JSON-ready)."""
    paths = {dg: F.free_path(hand, hand.digits[dg]) for dg in DIGITS}
    digits = {}
    for dg in DIGITS:
        d = hand.digits[dg]
        digits[dg] = {
            "servo": d.servo, "stall_tension_n": F.stall_tension(hand, dg),
            "joints": [{"name": j.name, "moment_arm_mm": j.moment_arm_mm, "stiffness_nmm_per_rad": j.stiffness_nmm,
                        "free_length_mm": j.free_length_mm, "range_deg": list(j.range_deg)} for j in d.joints],
            "route_wrap_deg": math.degrees(digit_wrap_rad(d)), "pad": {"material": d.pad_material, "mu": d.pad_mu},
            "flexion_order": F.flexion_order(hand, d), "curve": _curve(hand, dg, paths[dg]), "sources": d.sources}
    servos = {k: {"model": v.name, "voltage_v": v.voltage_v, "stall_torque_nmm": v.stall_torque_nmm,
                  "speed_deg_s": v.speed_deg_s, "datasheet": v.source} for k, v in hand.servos.items()}
    for k in hand.pulley_radius_mm:
        servos[k].update(pulley_radius_mm=hand.pulley_radius_mm[k], stall_tension_n=tension_n(hand, k))
    return {"servos": servos, "digits": digits, "grasp_forces": _pinches(hand, paths),
            "holding": [holding(hand, paths, o) for o in table_iv()],
            "cable_mu": hand.cable_mu, "equaliser": hand.equaliser, "sources": hand.sources,
            "model": "handcad.physics.force (PRB flexures, constant moment arms, capstan, friction holding)"}
