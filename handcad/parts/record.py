"""The assembly record of a part set (``manifest["assembly"]``, read by :mod:`handcad.check.record`): the
order a builder puts the parts together in, what holds each part, each tendon's whole route and the
flexures, gathered from what the builders record on the parts (no CAD kernel).

Only a set whose digits are all v2 (:mod:`handcad.parts.digits`) has one: the v1 digits have nothing to
record (nothing fastens them; :data:`handcad.core.partset.NO_RECORD`).

* ``fastenings``: the parts' own (``meta["fastenings"]``: the digits' clamp, pin, pad, palm, hub, horn and
  tension fastenings, a screw "into palm_back" going into ``palm_upper``, :data:`~handcad.core.partset.HOSTS`;
  each servo mount's screws from outside through its holder's wall), each
  pulley on its servo's horn (``horn``), each servo on its mount by the tab screws of its bag (``bag``), the
  lid's screws into the lower piece's rim (``screw``, their stack from the lid's meta ``rim_screws``); the
  wrist bay's own (the palm's base-plate screws into its top flange) are in its ``fastenings``.
* ``steps``: every part in exactly one step (:func:`step_of`), in the order of :func:`step_order`; each
  step's ``bought`` names the BOM's item keys (:func:`handcad.core.partset.fastener_counts`; a screw is
  bought for the step that drives it).
* ``tendons``: the palm's route (``palm_lower`` meta ``cable_routes``, from the pulley) then the digit's
  own segment (``tendon_segment``: guides, tip anchor, tensioner); the pulley's cable anchor from its meta.
* ``slots``: a finger's link-0 halves sliding into their socket (their ``slot`` meta, the printer's fit);
* ``flexures`` and ``moduli_mpa`` as the digits record them; ``envelope``: the hand's size against the
  person's, limits from ``templates/anatomy.toml`` ``[envelope]``.
"""
from __future__ import annotations

import numpy as np

from handcad.core import templates
from handcad.core.partset import HOSTS, NO_RECORD, fastener_counts, hosted
from handcad.design.profile import FINGERS

DIGITS = (*FINGERS, "thumb")
CABLE_SERVOS = ("thumb_flexion", "index", "middle", "ring_pinky")
SERVOS = ("thumb_abduction", *CABLE_SERVOS)
TENDON_SERVO = {"index": "index", "middle": "middle", "ring": "ring_pinky", "pinky": "ring_pinky",
                "thumb": "thumb_flexion"}


def step_order() -> list[str]:
    """The steps in the order a builder takes them: the palm and its servos, the thumb, the lid, the fingers,
    then each tendon threaded and tensioned, then the wiring."""
    return (["palm", "bay", *(f"servo_{s}" for s in SERVOS), "thumb_hub", "thumb", "lid"]
            + [s for f in FINGERS for s in (f"finger_{f}", f"mount_{f}")]
            + [f"tension_{d}" for d in DIGITS] + ["wiring"])


TITLES = {"palm": "The palm's lower piece", "bay": "The wrist bay under the palm", "thumb_hub": "The thumb's hub on "
          "the abduction servo", "thumb": "The thumb", "lid": "The palm's lid",
          "wiring": "The hand on the wrist socket, the controller and the supply"}


def title(step: str, parts=()) -> str:
    if step in TITLES:
        return TITLES[step]
    kind, _, what = step.partition("_")
    pulley = any(n.startswith("pulley_") for n in parts)
    what = what.replace("_", " ")
    return {"servo": f"The {what} servo, its mount" + (" and pulley" if pulley else ""), "finger": f"The {what} finger",
            "mount": f"The {what} finger on the palm", "tension": f"The {what} tendon: tip knot and tension"}[kind]


def step_of(name: str) -> str:
    """The step a part goes in (every part of a v2 set has one; ValueError names a part without)."""
    if name in ("palm_lower", "wrist_bay", "palm_upper"):
        return {"palm_lower": "palm", "wrist_bay": "bay", "palm_upper": "lid"}[name]
    for s in SERVOS:
        if name in (f"servo_{s}", f"servo_mount_{s}", f"pulley_{s}"):
            return f"servo_{s}"
    digit = name.split("_")[0]
    if digit in DIGITS:
        if name in (f"{digit}_tension_block", f"{digit}_tip_pad"):
            return f"tension_{digit}"
        if digit == "thumb":
            return "thumb_hub" if name == "thumb_base" else "thumb"
        return f"mount_{digit}" if name.startswith(f"{digit}_link0_") else f"finger_{digit}"
    raise ValueError(f"part {name!r} belongs to no assembly step")


def palm_fastenings(names: dict) -> list[dict]:
    """The palm side's fastenings: pulleys on horns, servos on mounts, the lid's screws."""
    out = []
    for s in SERVOS:
        servo, mount, pulley = f"servo_{s}", f"servo_mount_{s}", f"pulley_{s}"
        if servo in names and mount in names:
            out.append({"id": f"{servo}_tabs", "kind": "bag", "joins": [servo, mount], "step": f"servo_{s}",
                        "note": "the servo's two tab screws (its accessory bag) into the mount's pilots"})
        if servo in names and pulley in names:
            out.append({"id": f"{pulley}_horn", "kind": "horn", "joins": [servo, pulley], "step": f"servo_{s}",
                        "note": "the pulley on the servo's horn: the horn's centre screw and two screws into the horn"})
    for i, sc in enumerate((names.get("palm_upper") or {}).get("rim_screws") or []):
        out.append({"id": f"palm_upper_s{i + 1}", "kind": "screw", "joins": [*sc["clearance"], sc["into"]],
                    "step": step_of("palm_upper"), "screw": sc})
    return out


def fastenings_of(parts) -> list[dict]:
    names = {p.name: p.meta for p in parts}
    seen, out = set(), []
    for p in sorted(parts, key=lambda p: p.name):
        for rec in p.meta.get("fastenings") or []:
            if rec["id"] not in seen:
                seen.add(rec["id"])
                out.append(hosted(rec))
    return out + palm_fastenings(names)


def _bought(parts, fastenings, steps: list[str], owner_step: dict) -> dict[str, dict[str, float]]:
    """step -> {BOM item key: quantity}: each part's fasteners (as the BOM counts them) in the part's step, a
    recorded screw moved to the step that drives it; a servo in its step; each tendon's line where it is knotted
    into its pulley; the PET sheet where the first insert goes in; the controller and the supply in the wiring
    step. ``owner_step``: each part's step."""
    out = {s: {} for s in steps}
    for p in parts:
        st = owner_step[p.name]
        for item, n in fastener_counts(p.meta, p.quantity).items():
            out[st][item] = out[st].get(item, 0) + n
        if p.family == "servo":
            out[st][f"servo:{p.meta.get('model', '')}"] = 1
    by_name = {p.name: p for p in parts}
    receivers = {n for n, p in by_name.items() if p.meta.get("fasteners")}
    for f in fastenings:
        if f["kind"] != "screw":
            continue
        s = f["screw"]
        owner = s["into"] if s["into"] in receivers else s["clearance"][0]
        held = fastener_counts(by_name[owner].meta, 1) if owner in by_name else {}
        item = next((k for k in (f"screw:{s['key']}:{s['length_mm']:g}", f"screw:{s['key']}:0") if k in held), None)
        src, dst = owner_step.get(owner), f["step"]
        if item is None or src is None or src == dst or out[src].get(item, 0) < 1:
            continue
        out[src][item] -= 1
        out[dst][item] = out[dst].get(item, 0) + 1
    for piece in ("palm_lower", "wrist_bay"):      # the wrist flange's screws go into the wrist socket last
        p = by_name.get(piece)
        if p is not None and p.meta.get("wrist_flange"):
            key, st = f"screw:{p.meta.get('screw', '')}:0", owner_step[piece]
            if out[st].get(key):
                out["wiring"][key] = out["wiring"].get(key, 0) + out[st].pop(key)
    for d in DIGITS:                 # a tendon's line is cut and knotted into its pulley's anchor at the servo's step
        st = f"servo_{TENDON_SERVO[d]}" if f"servo_{TENDON_SERVO[d]}" in out else f"tension_{d}"
        if st in out:
            out[st][f"tendon:{d}"] = 1
    pet = min((steps.index(owner_step[p.name]) for p in parts if p.material == "pet"), default=None)
    if pet is not None:              # the PET sheet the inserts are cut from: where the first insert goes in
        out[steps[pet]]["sheet:pet"] = 1
    out["wiring"].update({"controller": 1, "supply": 1})
    return {s: {k: v for k, v in sorted(b.items()) if v} for s, b in out.items()}


def slots_of(parts) -> list[dict]:
    """The parts that slide into a socket (a finger's link-0 halves into palm_upper): their ``slot`` meta; the fit's
    clearances are the printer's (templates/printers.toml ``fits``)."""
    out = []
    for p in sorted(parts, key=lambda p: p.name):
        s = p.meta.get("slot")
        if isinstance(s, dict) and "host" in s:
            out.append({"id": f"{p.name}_socket", "part": p.name, "host": HOSTS.get(s["host"], s["host"]),
                        "fit": s.get("fit", ""), "min_mm": 0.0, "max_mm": 0.0, "insert": s["insert"]})
    return out


def tendons_of(parts, cable_d: float, mu: float, mu_source: str) -> list[dict]:
    """Each digit's tendon: the palm's route from its servo's pulley (its guides as the route records them),
    then the digit's own segment."""
    by_name = {p.name: p for p in parts}
    routes = {r["servo"]: r for r in (by_name["palm_lower"].meta.get("cable_routes") or [])}
    segs = {p.meta["tendon_segment"]["digit"]: p.meta["tendon_segment"] for p in parts if "tendon_segment" in p.meta}
    out = []
    for d in DIGITS:
        servo = TENDON_SERVO[d]
        seg, route = segs.get(d), routes.get(servo)
        if seg is None or route is None:
            continue
        guides = route.get("guides") or [None] * len(route["points"])
        pts = [{"p": [round(float(v), 4) for v in q], "body": "palm", "guide": g} for q, g in zip(route["points"], guides)]
        for q in seg["points"]:
            if np.linalg.norm(np.subtract(q["p"], pts[-1]["p"])) < 1e-3:
                pts.pop()                       # the route ends where the segment starts (the thumb's mouth)
            pts.append(q)
        pulley = by_name.get(f"pulley_{servo}")
        anchor = pulley.meta.get("anchor") if pulley is not None else None
        rec = {"id": d, "servo": servo, "cable_d_mm": cable_d, "mu": mu, "mu_source": mu_source, "points": pts,
               "anchor_tip": seg.get("anchor_tip"), "tensioner": seg.get("tensioner"),
               "abduction_invariant": d == "thumb"}
        if anchor:
            rec["anchor_pulley"] = {"part": pulley.name, "a": anchor["hole"][0], "b": anchor["hole"][1],
                                    "d_mm": anchor["hole_d_mm"]}
        out.append(rec)
    return out


def envelope_of(parts, design) -> dict:
    lim = templates.load("anatomy")["envelope"]
    lower = next(p for p in parts if p.name == "palm_lower")
    palm = [p.name for p in parts if p.family in ("palm", "wrist_bay")]
    return {"palm_parts": palm, "wrist_face_z_mm": round(float(lower.shape.BoundingBox().zmin), 4),
            "mode": lower.meta.get("layout", ""), "hand_length_mm": design.profile.hand_length_mm,
            "hand_breadth_mm": design.profile.hand_breadth_mm, "enforce": design.name != "paper",
            "limits": {k: float(lim[k]) for k in ("width_ratio", "thickness_mm", "length_ratio", "base_to_palm_mm")}}


def assembly_record(parts, design, hw=None):
    """The record (a dict) of a v2 set; :data:`~handcad.core.partset.NO_RECORD` for any other."""
    digits = {p.meta.get("digit") for p in parts if p.meta.get("version") == 2}
    if not set(DIGITS) <= digits:
        return NO_RECORD
    from handcad.core.catalogue import load_hardware
    hw = load_hardware() if hw is None else hw
    cable = templates.load("hardware")
    cable_key = cable["defaults"]["cable"]
    mu = float(cable["cable"][cable_key]["friction_on_pla"])
    mats = templates.load("materials")
    fast = fastenings_of(parts)
    step = {p.name: step_of(p.name) for p in parts}
    present = set(step.values()) | {f"tension_{d}" for d in DIGITS} | {"wiring"}
    steps = [s for s in step_order() if s in present]
    bought = _bought(parts, fast, steps, step)
    out_steps = []
    for s in steps:
        names = sorted(n for n, st in step.items() if st == s)
        out_steps.append({"id": s, "title": title(s, names), "parts": names,
                          "bought": [{"item": k, "quantity": v} for k, v in bought[s].items()],
                          "fastenings": [f["id"] for f in fast if f["step"] == s]})
    flex = []
    for p in sorted(parts, key=lambda p: p.name):
        for fx in p.meta.get("flexures") or []:
            arm = p.meta.get("base_moment_arm_mm" if fx["joint"] == "base" else "cable_moment_arm_mm")
            flex.append(dict(fx, moment_arm_mm=arm) if arm is not None else fx)
    return {"root": "palm_lower", "steps": out_steps, "fastenings": fast, "slots": slots_of(parts),
            "tendons": tendons_of(parts, hw.cable_diameter_mm, mu,
                                  f"templates/hardware.toml [cable.{cable_key}] friction_on_pla"),
            "flexures": flex,
            "moduli_mpa": {"tpu": float(mats["tpu"]["modulus_mpa"]), "pet": float(mats["pet"]["modulus_mpa"]),
                           "sources": {m: mats[m]["modulus_source"] for m in ("tpu", "pet")}},
            "envelope": envelope_of(parts, design)}
