"""Thumb v2: :func:`build_thumb_v2` -- the hub (``thumb_base``), the metacarpal (``thumb_link1_*``), link 2
bent at theta_4t (``thumb_link2_*``), the strip and PET across the flexion joint, the tip cap and the tension
block. See :mod:`handcad.parts.digits.thumbplan` for the construction."""
from __future__ import annotations

import numpy as np

from handcad.core.catalogue import load_hardware
from handcad.core.frames import frame
from handcad.design.poses import open_abduction
from handcad.parts.part import Part
from handcad.parts.digits import records as R
from handcad.parts.digits import solids as SO
from handcad.parts.digits import thumbsolids as TS
from handcad.parts.digits.catalogue import screw
from handcad.parts.digits.finger import AS_BUILT, MATING_UP
from handcad.parts.digits.joints import flexure_records
from handcad.parts.digits.params import DigitParams
from handcad.parts.digits.shapes import polygon_rings
from handcad.parts.digits.sheets import section_widths
from handcad.parts.digits.tension import tension_records
from handcad.parts.digits.thumbplan import settled_corner, thumb_plan
from handcad.parts.geometry import on_bed, transform
from handcad.parts.params import PartParams

ON_MINUS_X = np.array([[0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])  # -X face down
ON_PLUS_X = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])   # +X face down
KEYS = ("base", "link1_palmar", "link1_dorsal", "link2_palmar", "link2_dorsal", "flexure", "pet", "tip_pad",
        "tension_block")


def frames(lay):
    """{frame: local -> world}: M (metacarpal), D (link 2's distal part), H (the hub)."""
    s, c = lay.s, lay.c
    Hm = frame((1.0, 0.0, 0.0), (0.0, s, c), (0.0, -c, s), (0.0, 0.0, 0.0))
    return {"M": lay.M, "D": lay.M @ lay.MD, "H": lay.M @ Hm}


def _shapes(lay, dp, ts):
    """{key: (shape, frame, family, material, body, bed rotation in that frame, outline polygon)}."""
    p1, d1 = TS.metacarpal_halves(lay, dp)
    p2, d2 = TS.link2_halves(lay, dp, ts)
    (strip, s_poly), (pet, p_poly) = TS.strip_and_pet(lay, dp)
    return {"base": (TS.hub_solid(lay, dp), "H", "thumb", "pla", "thumb_base", np.eye(4), None),
            "link1_palmar": (p1, "M", "thumb", "pla", "thumb_link1", ON_PLUS_X, None),
            "link1_dorsal": (d1, "M", "thumb", "pla", "thumb_link1", ON_MINUS_X, None),
            "link2_palmar": (p2, "M", "thumb", "pla", "thumb_link2", ON_PLUS_X, None),
            "link2_dorsal": (d2, "M", "thumb", "pla", "thumb_link2", ON_MINUS_X, None),
            "flexure": (strip, "M", "flexure", "tpu", "thumb_link1", MATING_UP, s_poly),
            "pet": (pet, "M", "pet_insert", "pet", "thumb_link1", MATING_UP, p_poly),
            "tip_pad": (SO.cap_part(lay.sec, lay.tip, dp, faces="dorsal"), "D", "pad", "tpu", "thumb_link2", AS_BUILT, None),
            "tension_block": (SO.block_part(lay.sec, lay.tip, dp, ts), "D", "tension_block", "pla", "thumb_link2",
                              AS_BUILT, None)}


def _fastenings(lay, F, names, dp, ts):
    body = {"link1": "thumb_link1", "link2": "thumb_link2", "base": "thumb_base"}
    recs = [R.screw_record(F["M"], f"thumb_{s.id}", s, names, body[s.link], "thumb", dp) for s in lay.screws]
    for s in lay.extra_screws:
        fr = F["H"] if s.id.startswith("horn") else F["M"]
        extra = {"engagement_min_mm": dp.horn_engagement_min, "floor_min_mm": 0.0,
                 "note": "tip ends in the horn: the servo's gear boss lies right below it"} if s.rule == "horn" else None
        step = "thumb_hub" if s.rule == "horn" else "thumb"
        recs.append(R.screw_record(fr, f"thumb_{s.id}", s, names, body[s.link], step, dp, extra))
    recs += tension_records("thumb", lay, F["D"], names, dp, ts, "thumb_link2")
    return recs


def _tendon(lay, F, names, hw, dp) -> dict:
    M, D = F["M"], F["D"]
    sec, j, a, b = lay.sec, lay.joints["flexion"], lay.root_arc, lay.bend_arc
    y = sec.channel_y
    # a guided turn is recorded at its corner (the vertex of the path's polyline) with the arc inscribed there,
    # on the cable's own line: pulled taut it lies against the bore's inner wall, on an arc concentric with the
    # bore's of radius r_c (the bore's play inside it), tangent to its runs from the neighbouring points: the
    # corner where those tangents meet (:func:`settled_corner`); the guide's radius is the wall's
    r, cable_r = dp.thumb_bend_radius, hw.cable_diameter_mm / 2
    w = lambda Tm, q: np.asarray(R.wp(Tm, q), float)
    mouth = w(M, lay.axis_point(lay.chimney[1]))
    j_lo, j_hi = w(M, (0, y, j.lo - j.wedge_dz(sec, y))), w(M, (0, y, j.hi + j.wedge_dz(sec, y)))
    z0, z1 = lay.tip.slack_block
    tip = w(D, (0, lay.tip.groove_y, z0))

    def turn(arc, bore_r, prev, nxt, part, body):     # bore_r: the bore's radius round the arc (thumbsolids)
        r_c = r - (bore_r - cable_r)
        K = settled_corner(prev, w(M, arc.corner), nxt, w(M, arc.centre), r_c)
        return R.point(np.eye(4), K, body, R.guide(M, r_c - cable_r, names[part], arc.centre, arc.axis))
    pts = [R.point(M, lay.axis_point(lay.chimney[1]), "thumb_link1"),
           turn(a, lay.chimney[2], mouth, j_lo, "link1_palmar", "thumb_link1"),
           R.point(M, (0, y, j.lo - j.wedge_dz(sec, y)), "thumb_link1"),
           R.point(M, (0, y, j.hi + j.wedge_dz(sec, y)), "thumb_link2")]
    if b is not None:
        pts.append(turn(b, sec.channel_d / 2, j_hi, tip, "link2_palmar", "thumb_link2"))
    pts.append(R.point(D, (0, lay.tip.groove_y, z0), "thumb_link2"))
    return {"digit": "thumb", "cable_d_mm": hw.cable_diameter_mm, "points": pts,
            "entry_point": R.wp(M, lay.axis_point(lay.chimney[1])), "axis": [0.0, 0.0, 1.0],
            "anchor_tip": {"part": names["tension_block"], "a": R.wp(D, (0, lay.tip.groove_y, z0)),
                           "b": R.wp(D, (0, lay.tip.groove_y, z1 - lay.tip.notch[2])), "d_mm": hw.cable_diameter_mm,
                           "knot": "stopper knot (figure-eight or double overhand) in the block's notch"},
            "tensioner": {"part": names["tension_block"], "host": [names["link2_palmar"]], "axis": R.wv(D, (0, 0, 1)),
                          "travel_mm": round(lay.tip.travel, 4), "need_mm": round(lay.tip.need, 4),
                          "body": "thumb_link2", "screw": f"{names['tension_block']}_screw"},
            "moment_arm_mm": round(sec.arm, 6)}


def build_thumb_v2(design, params=None, hw=None, dp=None) -> list[Part]:
    """The thumb's parts, world coordinates at the open pose."""
    params = PartParams() if params is None else params
    hw = load_hardware() if hw is None else hw
    dp = DigitParams() if dp is None else dp
    lay = thumb_plan(design, params, hw, dp)
    ts = screw(dp.finger_screw)
    F = frames(lay)
    names = {k: f"thumb_{k}" for k in KEYS}
    names["base"] = "thumb_base"
    fast = _fastenings(lay, F, names, dp, ts)
    common = _common_meta(design, lay)
    B, n = TS._miter(lay)
    split_rec = [(R.wp(F["M"], B), R.wv(F["M"], n))]
    extra = {"flexure": {"flexures": flexure_records("thumb", lay, F["M"], names, hw, dp)},
             "link1_palmar": {"tendon_segment": _tendon(lay, F, names, hw, dp)},
             "link2_palmar": {"convex_split": split_rec}, "link2_dorsal": {"convex_split": split_rec},
             "base": {"hub_radius_mm": lay.hub["radius"], "hub_height_mm": lay.hub["height"]}}
    built = set(names.values())
    parts = []
    for key, (shape, fr, family, material, body, bed, poly) in _shapes(lay, dp, ts).items():
        name = names[key]
        T = F[fr]
        w = transform(shape, T)
        n_, by_len = R.count_fasteners(fast, name, built)
        if key == "base":
            n_["servo_horn"] = 1          # the horn's centre screw (servo bag), under the hub
        meta = dict(common, fastenings=[r for r in fast if r["joins"][0] == name], fasteners=n_,
                    fastener_lengths=by_len, **extra.get(key, {}))
        outline = None
        if poly is not None:
            meta.update(deformable="drawn straight, bends with the flexion joint", outline_area_mm2=round(poly.area, 6),
                        joint_widths_mm={"flexion": round(section_widths(poly, lay.joints["flexion"].z), 6)})
            outline = polygon_rings(poly) if family == "pet_insert" else None
        parts.append(Part(name, family, material, 1, w, body, on_bed(w, np.linalg.inv(T), bed), meta, outline))
    return parts


def _common_meta(design, lay) -> dict:
    th, sec, j = design.thumb, lay.sec, lay.joints["flexion"]
    return {"digit": "thumb", "thickness_mm": sec.T, "width_mm": sec.w, "l_1t_mm": th.l_1t, "l_2t_mm": th.l_2t,
            "l_3t_mm": th.l_3t, "theta_2t_deg": th.theta_2t, "theta_4t_deg": th.theta_4t,
            "joint_gap_mm": {"flexion": j.gap}, "channel_diameter_mm": sec.channel_d,
            "cable_moment_arm_mm": round(sec.arm, 6), "wedge_half_angle_deg": [j.alpha_deg],
            "open_abduction_deg": open_abduction(design), "split_y_mm": sec.y_s, "strip_mid_y_mm": sec.strip_mid,
            "version": 2}
