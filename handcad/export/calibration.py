"""calibration.json from the geometry: tendon excursion -> pulley angle -> pulse widths, and grasp presets.

Tendon excursion of a cable servo = sum over the flexure joints it closes of
(cable moment arm about the joint, mm) x (joint travel, rad); the moment arm
is the cable channel's offset from the strip's neutral plane, as built
(the shells' meta: ``cable_moment_arm_mm`` at the distal joint and the thumb's,
``base_moment_arm_mm`` at a finger's base joint, where the channel lies farther out). The servo turns
excursion / pulley radius (rad) between open and closed, centred in its
catalogue travel. The thumb-abduction servo drives the thumb base directly:
its horn turns by the abduction range; its "open" end is the top of the
range (adducted), its "closed" end the bottom (opposed across the palm). A left
hand's servos sit in mirrored mounts, so each turns the other way from open to
closed: its ``direction`` is the right hand's negated. Everything is checked against the
servo's catalogue travel and then validated by the same loader the servo
driver uses (:mod:`handcad.control.calibration_io`).
"""
from __future__ import annotations

import hashlib
import json
import math

from handcad.control.calibration_io import pulse_for_angle
from handcad.core import templates
from handcad.core.errors import HandcadError
from handcad.core.fileio import json_text
from handcad.design.schema import HandDesign, dumps

SCHEMA = 1
CABLE_SERVOS = {"index": ("index",), "middle": ("middle",), "ring_pinky": ("ring", "pinky"), "thumb_flexion": ("thumb",)}
MAESTRO_SPEED_UNIT_US_PER_S = 0.25 / 0.010     # 0.25 us per 10 ms


def design_sha256(design: HandDesign) -> str:
    """SHA-256 of the design file's bytes as handcad writes them (opt.json)."""
    return hashlib.sha256(dumps(design).encode("utf-8")).hexdigest()


def _meta(parts, pred, key):
    vals = {p.meta[key] for p in parts if pred(p) and key in p.meta}
    if len(vals) != 1:
        raise HandcadError(f"calibration: expected one value of {key!r} in the part set, found {sorted(vals)}")
    return float(vals.pop())


def moment_arm_mm(parts, digit: str, joint: str = "distal") -> float:
    """The cable's moment arm about one of a digit's joints (the thumb has one: its flexion)."""
    if digit == "thumb":
        return _meta(parts, lambda p: p.family == "thumb", "cable_moment_arm_mm")
    key = "base_moment_arm_mm" if joint == "base" else "cable_moment_arm_mm"
    return _meta(parts, lambda p: p.meta.get("finger") == digit and p.family == "finger_shell", key)


def pulley_radius_mm(parts, servo: str) -> float:
    return _meta(parts, lambda p: p.family == "pulley" and p.meta.get("servo") == servo, "radius_mm")


def excursion_mm(design: HandDesign, parts, digit: str) -> float:
    """Tendon pulled from open to fully closed: moment arm x joint travel over the digit's flexures."""
    jr = design.joint_ranges
    if digit == "thumb":
        return moment_arm_mm(parts, digit) * math.radians(jr.thumb_flexion[1] - jr.thumb_flexion[0])
    return (moment_arm_mm(parts, digit, "base") * math.radians(jr.finger_proximal[1] - jr.finger_proximal[0])
            + moment_arm_mm(parts, digit, "distal") * math.radians(jr.finger_distal[1] - jr.finger_distal[0]))


def tendon_lengths_mm(design: HandDesign, parts) -> dict[str, float]:
    """Routed length of each digit's tendon (mm): along the digit from its tip anchor to its
    base, straight on to its servo's pulley, plus the turns kept on the pulley."""
    import numpy as np

    from handcad.design import kinematics as K

    wraps = templates.load("prices")["allowances"]["cable_pulley_wraps"]
    pulleys = {p.meta.get("servo"): p for p in parts if p.family == "pulley"}
    bases = K.finger_bases(design)
    out = {}
    for servo, digits in CABLE_SERVOS.items():
        pul = pulleys[servo]
        c = pul.shape.BoundingBox().center
        centre = np.array([c.x, c.y, c.z])
        on_pulley = 2 * math.pi * float(pul.meta["radius_mm"]) * wraps
        for d in digits:
            if d == "thumb":
                pts = K.thumb_points(design, -90.0, 0.0)
                along, base = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))), pts[0]
            else:
                along, base = design.fingers[d].l1 + design.fingers[d].l2, bases[d]
            out[d] = along + float(np.linalg.norm(centre - base)) + on_pulley
    return out


def _speed_units(spec, deg_s: float) -> int:
    us_per_s = deg_s * (spec.pulse_max_us - spec.pulse_min_us) / spec.travel_deg
    return max(1, int(us_per_s / MAESTRO_SPEED_UNIT_US_PER_S))


def _servo_entry(name, channel, spec, drives, radius, exc, turn_deg, direction, motion):
    if not 0.0 < turn_deg <= spec.travel_deg:
        raise HandcadError(f"calibration: servo {name} ({spec.name}) would turn {turn_deg:.1f} deg, "
                           f"outside its catalogue travel 0..{spec.travel_deg:g} deg")
    open_deg = 0.5 * (spec.travel_deg - turn_deg)
    closed_deg = open_deg + turn_deg

    def pulse(angle_deg):      # the loader's convention (calibration_io): a reversed servo runs from the high pulse
        return pulse_for_angle(angle_deg, spec.pulse_min_us, spec.pulse_max_us, spec.travel_deg, int(direction))
    return {"channel": channel, "model": spec.key, "drives": list(drives),
            "pulse_min_us": spec.pulse_min_us, "pulse_max_us": spec.pulse_max_us, "travel_deg": spec.travel_deg,
            "pulley_radius_mm": radius, "excursion_mm": exc,
            "open": {"angle_deg": open_deg, "pulse_us": pulse(open_deg)},
            "closed": {"angle_deg": closed_deg, "pulse_us": pulse(closed_deg)},
            "direction": int(direction), "speed_limit": _speed_units(spec, motion["max_speed_deg_s"]),
            "accel_limit": int(motion["accel_limit"])}


def build(design: HandDesign, parts, hardware) -> dict:
    """The calibration document (schema 1) for a design and its built parts."""
    ctl = templates.load("controller")
    grasps = templates.load("grasps")
    motion = ctl["motion"]
    servos = {}
    turn = -1 if design.side == "left" else 1       # a mirrored servo mount turns the other way to close
    tendons = tendon_lengths_mm(design, parts)
    for name, digits in CABLE_SERVOS.items():
        spec = hardware.cable_servo
        exc = max(excursion_mm(design, parts, d) for d in digits)
        radius = pulley_radius_mm(parts, name)
        servos[name] = _servo_entry(name, ctl["channels"][name], spec, digits, radius, exc,
                                    math.degrees(exc / radius), motion["cable_direction"] * turn, motion)
        # beyond the driver's schema: what the maker needs to string the tendon
        servos[name]["tendon"] = {d: {"moment_arms_mm": ({"flexion": moment_arm_mm(parts, d)} if d == "thumb" else
                                                         {j: moment_arm_mm(parts, d, j) for j in ("base", "distal")}),
                                      "excursion_mm": excursion_mm(design, parts, d),
                                      "routed_length_mm": tendons[d]} for d in digits}
    spec = hardware.abduction_servo
    lo, hi = design.joint_ranges.thumb_abduction
    # direct drive: "pulley" = the horn that carries the thumb base, "excursion" = its rim's arc
    horn = spec.horn_radius_mm
    servos["thumb_abduction"] = _servo_entry("thumb_abduction", ctl["channels"]["thumb_abduction"], spec, ("thumb",),
                                             horn, horn * math.radians(hi - lo), hi - lo,
                                             motion["abduction_direction"] * turn, motion)
    doc = {"schema": SCHEMA, "design": {"name": design.name, "sha256": design_sha256(design)},
           "controller": dict(ctl["controller"]), "servos": servos,
           "presets": {k: dict(v) for k, v in grasps["preset"].items()},
           "timing": dict(grasps["timing"]), "safe_pose": "open", "history": []}
    from handcad.control.calibration_io import parse_calibration
    parse_calibration(json.loads(json.dumps(doc)), source="calibration.json (generated)")
    return doc


def dumps_calibration(doc: dict) -> str:
    return json_text(doc)
