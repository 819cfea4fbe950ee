"""Fingers v2: :func:`build_finger_v2` (index, middle, ring, pinky).

Per finger (names ``<finger>_<piece>``): three links of two PLA halves each (``link0`` the knuckle block in
the palm's socket, on body "palm"; ``link1``; ``link2`` with the tip), one TPU strip (``flexure``) from
link 0 to the tip and one PET sheet (``pet``) on it, TPU pads (``link1_pad``, ``link2_pad`` where it fits,
``tip_pad``: the cap over the tip) and the tension block (``tension_block``). Each link's halves clamp
the strip and the PET with two screws through them (they key the strip: no link slides along it); link 0
is located by two printed pins and screwed into the palm's back wall. See :mod:`handcad.parts.digits.section`
for the cross-section, :mod:`handcad.parts.digits.tipplan` for the tensioner and
:mod:`handcad.parts.digits.records` for the meta records.
"""
from __future__ import annotations

import numpy as np

from handcad.core.catalogue import load_hardware
from handcad.core.frames import rot_x
from handcad.design import kinematics
from handcad.parts.part import Part
from handcad.parts.digits import records as R
from handcad.parts.digits import solids as SO
from handcad.parts.digits.catalogue import screw
from handcad.parts.digits.joints import flexure_records
from handcad.parts.digits.params import DigitParams
from handcad.parts.digits.path import finger_tendon
from handcad.parts.geometry import on_bed, transform
from handcad.parts.params import PartParams

MATING_DOWN = rot_x(-90.0)      # palmar halves: the mating face on the bed; dorsal halves: the dorsal face
MATING_UP = rot_x(90.0)         # the strip and the pads (their palmar face on the bed, pegs up)
AS_BUILT = np.eye(4)            # the cap (open end down) and the tension block (proximal face down)


def _names(finger):
    keys = ["link0_palmar", "link0_dorsal", "link1_palmar", "link1_dorsal", "link2_palmar", "link2_dorsal",
            "flexure", "pet", "link1_pad", "link2_pad", "tip_pad", "tension_block"]
    return {k: f"{finger}_{k}" for k in keys}


def _shapes(lay, dp, ts):
    """{key: (local shape, family, material, body key, bed rotation, outline)}."""
    out = {}
    for link in ("link0", "link1", "link2"):
        pal, dor = SO.link_halves(lay, link, dp, ts)
        out[f"{link}_palmar"] = (pal, "finger_shell", "pla", link, MATING_DOWN, None)
        out[f"{link}_dorsal"] = (dor, "finger_shell", "pla", link, MATING_DOWN, None)
    (strip, s_poly), (pet, p_poly) = SO.strip_and_pet(lay, dp)
    out["flexure"] = (strip, "flexure", "tpu", "link1", MATING_UP, s_poly)
    out["pet"] = (pet, "pet_insert", "pet", "link1", MATING_UP, p_poly)
    for pad in lay.pads:
        out[f"{pad.link}_pad"] = (SO.pad_part(lay, pad, dp), "pad", "tpu", pad.link, MATING_UP, None)
    out["tip_pad"] = (SO.cap_part(lay.sec, lay.tip, dp), "pad", "tpu", "link2", AS_BUILT, None)
    out["tension_block"] = (SO.block_part(lay.sec, lay.tip, dp, ts), "tension_block", "pla", "link2", AS_BUILT, None)
    return out


def _fastenings(finger, lay, T, names, dp, ts):
    body = lambda link: "palm" if link == "link0" else f"{finger}_{link}"
    recs = []
    for s in lay.screws:
        step = f"mount_{finger}" if s.step == "mount" else f"finger_{finger}"
        extra = None
        if s.into == "palm_back":
            extra = {"pilot_depth_mm": round(s.stack.pilot_bottom - (lay.sec.T + dp.socket_clearance), 4),
                     "socket_clearance_mm": dp.socket_clearance}
        recs.append(R.screw_record(T, f"{finger}_{s.id}", s, names, body(s.link), step, dp, extra))
    for p in lay.pins:
        recs.append(R.pin_record(T, f"{finger}_{p.id}", p, names["link0_dorsal"],
                                 [names["link0_dorsal"], names["flexure"], names["pet"], names["link0_palmar"]],
                                 "palm", f"mount_{finger}"))
    for pad in lay.pads:
        nm = names[f"{pad.link}_pad"]
        overlap = (pad.head_d - pad.peg_d - dp.peg_fit) / 2
        recs.append(R.snap_record(T, nm, nm, [names[f"{pad.link}_palmar"], names["flexure"]], (0, -1, 0), overlap,
                                  body(pad.link), f"finger_{finger}",
                                  {"pegs": [R.wp(T, (x, lay.sec.y_s, z)) for x, z in pad.pegs]}))
    from handcad.parts.digits.tension import tension_records
    recs += tension_records(finger, lay, T, names, dp, ts, body("link2"))
    return recs


def build_finger_v2(design, finger: str, params=None, hw=None, dp=None) -> list[Part]:
    """The parts of one finger, world coordinates at the open pose (see the module doc)."""
    params = PartParams() if params is None else params
    hw = load_hardware() if hw is None else hw
    dp = DigitParams() if dp is None else dp
    from handcad.parts.digits.plan import finger_plan
    lay = finger_plan(design, finger, params, hw, dp)
    ts = screw(dp.finger_screw)
    T = kinematics.finger_base2world(design, finger)
    inv = np.linalg.inv(T)
    names = _names(finger)
    fast = _fastenings(finger, lay, T, names, dp, ts)
    common = _common_meta(finger, lay, design)
    extra = {names["flexure"]: {"flexures": flexure_records(finger, lay, T, names, hw, dp)},
             names["link0_palmar"]: {"tendon_segment": finger_tendon(finger, lay, T, names, hw)}}
    slot = {"host": "palm_back", "fit": "slide", "insert": R.wv(T, (0, 0, -1)), "frame": T.round(6).tolist(),
            "box_mm": [[-lay.sec.w / 2, -lay.sec.half, lay.z0], [lay.sec.w / 2, lay.sec.half, lay.links["link0"].zb]]}
    parts = []
    for key, (shape, family, material, link, bed, poly) in _shapes(lay, dp, ts).items():
        name = names[key]
        w = transform(shape, T)
        own = [r for r in fast if r["joins"][0] == name]
        n, by_len = R.count_fasteners(fast, name)
        meta = dict(common, fastenings=own, fasteners=n, fastener_lengths=by_len, **extra.get(name, {}))
        if key.startswith("link0"):
            meta["slot"] = slot
        if family in ("flexure", "pet_insert"):
            from handcad.parts.digits.sheets import section_widths
            meta["deformable"] = "drawn straight, bends with the joints"
            meta["outline_area_mm2"] = round(poly.area, 6)
            meta["joint_widths_mm"] = {j.name: round(section_widths(poly, j.z), 6) for j in lay.joints.values()}
        outline = None
        if family == "pet_insert":
            from handcad.parts.digits.shapes import polygon_rings
            outline = polygon_rings(poly)
        body = "palm" if link == "link0" else f"{finger}_{link}"
        parts.append(Part(name, family, material, 1, w, body, on_bed(w, inv, bed), meta, outline))
    return parts


def _common_meta(finger, lay, design) -> dict:
    sec, j = lay.sec, lay.joints
    links = design.fingers[finger]
    return {"finger": finger, "digit": finger, "l1_mm": links.l1, "l2_mm": links.l2, "thickness_mm": sec.T,
            "width_mm": sec.w, "joint_gap_mm": {"base": j["base"].gap, "distal": j["distal"].gap},
            "channel_diameter_mm": sec.channel_d, "cable_moment_arm_mm": round(sec.arm, 6),
            "base_moment_arm_mm": round(sec.arm, 6),            "wedge_half_angle_deg": [j["base"].alpha_deg, j["distal"].alpha_deg], "split_y_mm": sec.y_s,
            "strip_mid_y_mm": sec.strip_mid, "version": 2}
