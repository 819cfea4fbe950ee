"""The physical figures of one built hand, read from what the export folder records (no CAD kernel).

Sources, in order (each figure names where it came from in ``Digit.sources``):

* the manifest's ``"assembly"`` (the rebuilt mechanism: ``tendons``, ``flexures``, ``moduli_mpa``) when
  present;
* the parts' meta: ``cable_moment_arm_mm`` of the shells (``base_moment_arm_mm`` at a finger's base joint), the flexure strip's width, thickness and
  ``joint_gap_mm`` (its free length), the PET insert's ``sheet_thickness_mm``, the pulleys' ``radius_mm``,
  the palm's ``cable_routes``;
* ``calibration.json`` (pulley radius, excursion) and ``opt.json`` (links, joint ranges, frames);
* the templates: servo datasheet figures (``hardware.toml``), moduli and friction (``materials.toml``).

Fallbacks for today's folders (no ``"assembly"``): the PET insert is as wide as the strip it is cut
beside (parts/pet.py), the flexure stiffness is :func:`handcad.design.flexure.joint_stiffness` of the
strip and PET sections from the meta, the tendon runs at the channel offset (the moment arm) along
each digit, and its palm route is the palm's recorded ``cable_routes``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from handcad.core import templates
from handcad.core.errors import InputError
from handcad.design import kinematics as K
from handcad.design.flexure import joint_stiffness
from handcad.design.poses import metacarpal_frame, open_abduction
from handcad.design.profile import FINGERS
from handcad.physics.servo import ServoFigures, servo_figures

DIGITS = (*FINGERS, "thumb")
SERVO_OF = {"index": "index", "middle": "middle", "ring": "ring_pinky", "pinky": "ring_pinky", "thumb": "thumb_flexion"}
CABLE_SERVOS = ("index", "middle", "ring_pinky", "thumb_flexion")


@dataclass
class Joint:
    name: str                    # "base" | "distal" | "flexion"
    z_mm: float                  # pivot along the digit frame's Z
    range_deg: tuple[float, float]
    moment_arm_mm: float
    stiffness_nmm: float         # PRB K, N*mm/rad
    free_length_mm: float
    pivot_y_mm: float = 0.0      # the pivot off the digit frame's Z axis along its Y (a strip's mid-plane)


@dataclass
class Digit:
    name: str
    servo: str
    frame: np.ndarray            # digit frame -> world at the open pose (X flexion axis, Y dorsal, Z along)
    joints: list[Joint]
    links_mm: list[float]        # segment lengths from the last joint to the tip (thumb: l_2t, l_3t)
    bend_deg: float              # the thumb's fixed bend theta_4t between them (0 for a finger)
    thickness_mm: float
    pad_mu: float                # friction of the digit's contact surface on objects
    pad_material: str
    route: np.ndarray            # palm route, world mm, from the servo end to the digit's entry
    sources: dict = field(default_factory=dict)
    way_in_wrap_rad: float = 0.0     # turns from the route's last run into the digit's channel (the thumb's mouth
                                     # and root bend, from the metacarpal's recorded cable line)


@dataclass
class Hand:
    design: object
    digits: dict                 # name -> Digit
    servos: dict                 # cable servo name -> ServoFigures (+ thumb_abduction)
    pulley_radius_mm: dict       # cable servo name -> mm
    excursion_mm: dict           # cable servo name -> calibration.json's excursion
    cable_mu: float
    equaliser: bool              # ring + pinky on a floating pulley (else one rigid pulley)
    assembly: dict | None
    sources: dict = field(default_factory=dict)


def _parts_by_name(parts) -> dict:
    return {p["name"]: p for p in parts}


def _meta_of(parts, pred) -> list[dict]:
    return [p.get("meta") or {} for p in parts if pred(p)]


def _one(values, what):
    vals = sorted({round(float(v), 9) for v in values if v is not None})
    if len(vals) != 1:
        raise InputError(what, vals, "expected exactly one value in the part set")
    return vals[0]


def _digit_meta(parts, digit) -> dict:
    if digit == "thumb":
        return {"shell": _meta_of(parts, lambda p: p["family"] == "thumb"),
                "strip": _meta_of(parts, lambda p: p["family"] == "flexure" and p["name"].startswith("thumb")),
                "pet": _meta_of(parts, lambda p: p["family"] == "pet_insert" and p["name"].startswith("thumb"))}
    is_f = lambda p: (p.get("meta") or {}).get("finger") == digit
    return {"shell": _meta_of(parts, lambda p: p["family"] == "finger_shell" and is_f(p)),
            "strip": _meta_of(parts, lambda p: p["family"] == "flexure" and is_f(p)),
            "pet": _meta_of(parts, lambda p: p["family"] == "pet_insert" and is_f(p))}


def moduli(assembly) -> dict:
    """Young's moduli (MPa) of the flexure layers: the assembly's, else materials.toml's."""
    mats = templates.load("materials")
    out = {"tpu": float(mats["tpu"]["modulus_mpa"]), "pet": float(mats["pet"]["modulus_mpa"])}
    if assembly and assembly.get("moduli_mpa"):
        out.update({k: float(v) for k, v in assembly["moduli_mpa"].items() if k != "sources"})
    return out


def _layer(spec, E):
    """(E, w, t) of one recorded layer: {"width_mm", "thickness_mm"} or [w, t]; None/absent: no layer."""
    if not spec:
        return None
    if isinstance(spec, dict):
        w, t = spec.get("width_mm"), spec.get("thickness_mm")
    else:
        w, t = spec[0], spec[1]
    return None if not w or not t else (E, float(w), float(t))


def _fallback_joints(design, digit, meta, E) -> list[Joint]:
    """Joints from the parts' meta: strip section (notched at a finger's base), PET beside it, the gap."""
    strip, pet = meta["strip"][0], (meta["pet"][0] if meta["pet"] else {})
    arm = _one([m.get("cable_moment_arm_mm") for m in meta["shell"]], f"{digit}.cable_moment_arm_mm")
    base_arm = arm if digit == "thumb" else _one([m.get("base_moment_arm_mm", m.get("cable_moment_arm_mm"))
                                                  for m in meta["shell"]], f"{digit}.base_moment_arm_mm")
    L = float(strip["joint_gap_mm"])
    w, t = float(strip["strip_width_mm"]), float(strip["strip_thickness_mm"])
    t_pet = float(pet.get("sheet_thickness_mm", 0.0))
    jr = design.joint_ranges
    if digit == "thumb":
        z = [float(design.thumb.l_1t)]
        names, ranges, widths = ["flexion"], [tuple(jr.thumb_flexion)], [w]
    else:
        z = [float(v) for v in strip.get("joints_z_mm", [0.0, design.fingers[digit].l1])]
        names, ranges = ["base", "distal"], [tuple(jr.finger_proximal), tuple(jr.finger_distal)]
        widths = [float(strip.get("base_joint_width_mm") or w), w]
    thick = [float(strip.get("base_joint_thickness_mm") or t), t] if digit != "thumb" else [t]
    out = []
    pet_widths = [float(pet.get("base_joint_width_mm") or w), w]      # across the PET's window at a finger's base
    for n, zz, rg, ws, ts, wp in zip(names, z, ranges, widths, thick, pet_widths):
        layers = [(E["tpu"], ws, ts)] + ([(E["pet"], wp, t_pet)] if t_pet > 0 else [])
        out.append(Joint(n, zz, rg, base_arm if n == "base" else arm, joint_stiffness(layers, L), L))
    return out


def _assembly_joints(design, digit, flexures, E, arm) -> list[Joint]:
    jr = design.joint_ranges
    rng = {"base": tuple(jr.finger_proximal), "distal": tuple(jr.finger_distal), "flexion": tuple(jr.thumb_flexion)}
    out = []
    for fx in sorted(flexures, key=lambda f: float(f["z_mm"])):
        if fx.get("layers"):      # the digits' records: each layer's own modulus, width and thickness
            layers = [(float(x["modulus_mpa"]), float(x["width_mm"]), float(x["thickness_mm"])) for x in fx["layers"]]
        else:
            layers = [x for x in (_layer(fx.get("strip"), E["tpu"]), _layer(fx.get("pet"), E["pet"])) if x]
        L = float(fx["free_length_mm"])
        out.append(Joint(fx["joint"], float(fx["z_mm"]), rng[fx["joint"]], float(fx.get("moment_arm_mm", arm)),
                         joint_stiffness(layers, L), L, float(fx.get("pivot_y_mm", 0.0))))
    return out


def digit_frame(design, digit) -> np.ndarray:
    if digit == "thumb":
        return metacarpal_frame(design, open_abduction(design))
    return K.finger_base2world(design, digit)


def _pad(parts, digit) -> tuple[str, float]:
    """The material an object touches on this digit: a TPU pad part if the set has one, else the shell's."""
    mats = templates.load("materials")
    pads = [p for p in parts if p["family"] in ("pad", "finger_pad", "pads")
            and ((p.get("meta") or {}).get("finger") == digit or p["name"].startswith(digit))]
    mat = pads[0]["material"] if pads else "pla"
    return mat, float(mats[mat]["friction_coefficient"])


def _route(parts, servo) -> np.ndarray:
    """The palm's recorded route of a cable servo (world mm): pulley tangent first, digit entry last."""
    for m in _meta_of(parts, lambda p: p["family"] == "palm"):
        for r in m.get("cable_routes", []) or []:
            if r.get("servo") == servo:
                return np.asarray(r["points"], dtype=float)
    return np.zeros((0, 3))


def route_wrap_rad(points) -> float:
    """Total turning angle of a polyline (rad): the capstan wrap of a cable bending only at its points."""
    from handcad.check.cable import wrap
    return wrap(points)[0] if len(points) > 2 else 0.0


def _digit(design, parts, digit, assembly, E) -> Digit:
    meta = _digit_meta(parts, digit)
    if not meta["shell"] or not meta["strip"]:
        raise InputError(f"parts.{digit}", None, "the part set has no shells or flexure strip for this digit")
    arm = _one([m.get("cable_moment_arm_mm") for m in meta["shell"]], f"{digit}.cable_moment_arm_mm")
    flex = [f for f in (assembly or {}).get("flexures", []) if f.get("digit") == digit]
    src = {}
    own = [f for m in meta["strip"] for f in (m.get("flexures") or []) if f.get("digit") == digit]
    if flex:
        joints, src["joints"] = _assembly_joints(design, digit, flex, E, arm), "manifest assembly.flexures"
    elif own:
        flex = own
        joints, src["joints"] = _assembly_joints(design, digit, own, E, arm), "the strip's flexures (its meta)"
    else:
        joints, src["joints"] = _fallback_joints(design, digit, meta, E), "parts' meta (strip, PET, joint gap)"
    thick = float(meta["shell"][0].get("thickness_mm", 8.0))
    if digit == "thumb":
        links, bend = [float(design.thumb.l_2t), float(design.thumb.l_3t)], float(design.thumb.theta_4t)
    else:
        links, bend = [float(design.fingers[digit].l2)], 0.0
    frame = np.asarray(flex[0]["frame"], float) if flex and flex[0].get("frame") else digit_frame(design, digit)
    mat, mu = _pad(parts, digit)
    servo = SERVO_OF[digit]
    route = _route(parts, servo)
    src["route"] = "palm cable_routes" if len(route) else "none recorded"
    way_in = 0.0
    line = next((c["points"] for m in meta["shell"] for c in (m.get("channels") or []) if c.get("points")), None)
    if digit == "thumb" and line is not None and len(route) >= 2:
        way_in = route_wrap_rad(np.vstack([route[-2:], np.asarray(line, float)[1:]]))
        src["way_in"] = "the metacarpal's cable line (channels)"
    return Digit(digit, servo, frame, joints, links, bend, thick, mu, mat, route, src, way_in)


def digit_wrap_rad(d: Digit) -> float:
    """The capstan wrap from the servo to the digit's first joint: the palm route's turns and its way in."""
    return route_wrap_rad(d.route) + d.way_in_wrap_rad


def hand_figures(design, parts, calibration: dict | None, assembly: dict | None = None,
                 cable_servo: str | None = None, abduction_servo: str | None = None,
                 voltage_v: float | None = None) -> Hand:
    """Every figure the force model and the simulation use, for a design and its manifest part table."""
    hw = templates.load("hardware")
    cable_key = hw["defaults"]["cable"]
    cable_mu = float(hw["cable"][cable_key].get("friction_on_pla", 0.15))
    E = moduli(assembly)
    digits = {d: _digit(design, parts, d, assembly, E) for d in DIGITS}
    radius, exc = {}, {}
    pulleys = {(p.get("meta") or {}).get("servo"): p["meta"] for p in parts if p["family"] == "pulley"}
    cal = (calibration or {}).get("servos", {})
    for s in CABLE_SERVOS:
        if s in pulleys and "radius_mm" in pulleys[s]:
            radius[s] = float(pulleys[s]["radius_mm"])
        elif s in cal:
            radius[s] = float(cal[s]["pulley_radius_mm"])
        else:
            raise InputError(f"pulley_{s}.radius_mm", None, "neither the parts' meta nor calibration.json has it")
        exc[s] = float(cal[s]["excursion_mm"]) if s in cal else None
    V = float(voltage_v if voltage_v is not None else hw.get("supply", {}).get("voltage_v", 5.0))
    cs = cable_servo or hw["defaults"]["cable_servo"]
    ab = abduction_servo or hw["defaults"]["abduction_servo"]
    servos = {s: servo_figures(hw["servo"], cs, V) for s in CABLE_SERVOS}
    servos["thumb_abduction"] = servo_figures(hw["servo"], ab, V)
    tendons = (assembly or {}).get("tendons", [])
    eq = any(t.get("servo") == "ring_pinky" and len(t.get("points", [])) and
             {"ring", "pinky"} <= {str(p.get("body", "")).split("_")[0] for p in t["points"]} for t in tendons)
    return Hand(design, digits, servos, radius, exc, cable_mu, eq, assembly,
                {"voltage_v": V, "cable": cable_key, "cable_servo": cs, "abduction_servo": ab, "moduli_mpa": E})


def tension_n(hand: Hand, servo: str) -> float:
    """Cable tension at the servo's stall (N): stall torque / pulley radius."""
    return hand.servos[servo].stall_torque_nmm / hand.pulley_radius_mm[servo]


__all__ = ["Hand", "Digit", "Joint", "ServoFigures", "hand_figures", "tension_n", "route_wrap_rad", "digit_wrap_rad", "DIGITS",
           "SERVO_OF", "CABLE_SERVOS"]
