"""The thumb's layout (numpy only): the metacarpal on the hub, the cable down the abduction axis, link 2 bent
at theta_4t with the tip's tensioner, and :func:`thumb_interface` for the palm.

Frames: M, the metacarpal frame at the open abduction (handcad.design.poses.metacarpal_frame: origin at the
thumb base, X the flexion axis, Z along the metacarpal, Y dorsal); D, link 2's distal frame (origin at the
bend on link 2's axis, Z along the distal part, the tip's end face at z = l_3t): D -> M = Tz(l_1t + l_2t) Rx(theta_4t).
The world's z axis (the abduction axis) is s Z - c Y in M (s, c = sin, cos theta_2t).

* thumb_base, the hub: a disc of radius r_hub, top face at world z = 0, screwed to the abduction horn by two
  screws at the horn's screw circle (tips in the horn), with two tapped bosses rising into the metacarpal;
* the metacarpal's halves are trimmed by the hub plane and behind the axis (rho >= -r_hub) and screwed from
  above into the bosses; two access bores over the horn screws keep them reachable;
* the chimney, a fin across the metacarpal's palmar face around the abduction axis (the width of the thumb,
  2 x chimney_r thick across the axis), takes the cable coming down the axis in its bore; in the root the channel bends (radius thumb_bend_radius) into the metacarpal's
  channel: abduction turns the thumb about the cable's own line and does not change its length.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from handcad.core.catalogue import load_hardware
from handcad.core.errors import InputError
from handcad.core.frames import rot_x, translate
from handcad.design.poses import metacarpal_frame, open_abduction
from handcad.parts.digits import stack as S
from handcad.parts.digits.catalogue import flexure_materials, screw
from handcad.parts.digits.layout import DOWN, FingerLayout, Link, ScrewAt, rules, screw_window
from handcad.parts.digits.params import DigitParams
from handcad.parts.digits.section import digit_section, make_joint
from handcad.parts.digits.tipplan import tendon_need, tip_plan
from handcad.parts.params import PartParams



@dataclass
class Arc:
    start: np.ndarray
    end: np.ndarray
    centre: np.ndarray
    axis: np.ndarray
    angle_deg: float
    corner: np.ndarray


@dataclass
class ThumbLayout(FingerLayout):
    M: np.ndarray = None                  # M -> world
    MD: np.ndarray = None                 # D -> M
    s: float = 0.0
    c: float = 1.0
    z_bend: float = 0.0
    bend_deg: float = 0.0
    root_arc: Arc = None
    bend_arc: Arc = None
    chimney: tuple = ()                   # (t_face, t_top, r_bore, r_outer) along the world z axis
    hub: dict = field(default_factory=dict)
    extra_screws: list = field(default_factory=list)    # hub->metacarpal and hub->horn (their own frames)

    def axis_point(self, t) -> np.ndarray:
        """The point of the abduction axis at world height t, in M."""
        return np.array([0.0, -self.c * t, self.s * t])


def fillet_arc(corner, d_in, d_out, radius) -> Arc:
    """The arc of ``radius`` tangent to a path arriving along d_in at ``corner`` and leaving along d_out."""
    d_in, d_out = (np.asarray(v, float) / np.linalg.norm(v) for v in (d_in, d_out))
    phi = math.acos(float(np.clip(np.dot(d_in, d_out), -1.0, 1.0)))
    t = radius * math.tan(phi / 2)
    n = d_out - np.dot(d_out, d_in) * d_in
    n /= np.linalg.norm(n)
    start = corner - t * d_in
    ax = np.cross(d_in, d_out)
    ax /= np.linalg.norm(ax)
    return Arc(start, corner + t * d_out, start + radius * n, ax, math.degrees(phi), np.asarray(corner, float))


def settled_corner(P, K, N, c, radius, steps: int = 40):
    """The corner K of a path P -> K -> N whose arc of ``radius`` inscribed at K (tangent to both runs,
    :func:`~handcad.parts.digits.thumbplan.fillet_arc`) has its centre at c: K moved until the inscribed arc's
    centre is c (each step moves the centre about as far as K)."""
    P, K, N, c = (np.asarray(v, float) for v in (P, K, N, c))
    for _ in range(steps):
        err = c - fillet_arc(K, K - P, N - K, radius).centre
        K = K + err
        if np.linalg.norm(err) < 1e-7:
            break
    return K


def mouth_guide(S, G, E, r0, R, flare_deg, r_cab, part: str):
    """(corner, guide) of a cable that runs S -> G along a bore of radius r0 and leaves it at G, on a face,
    through a radiused mouth (:func:`handcad.parts.digits.shapes.radiused_mouth`: its wall an arc of radius R
    tangent to the bore, opening by flare_deg), towards E. Pulled taut it lies over the mouth's arc on the side
    it turns to: the arc's centre c is R + r0 off the bore's axis there, R sin(flare) inside the face; the
    recorded corner is where the cable's runs from S and to E, tangent to the circle of R + r_cab round c, meet
    (:func:`settled_corner`), and the guide's radius is the wall's, R."""
    S, G, E = (np.asarray(v, float) for v in (S, G, E))
    u = (G - S) / np.linalg.norm(G - S)
    v = (E - G) / np.linalg.norm(E - G)
    n = v - (v @ u) * u
    n /= np.linalg.norm(n)
    c = G - u * R * math.sin(math.radians(flare_deg)) + (r0 + R) * n
    K = settled_corner(S, G, E, c, R + r_cab)
    axis = np.cross(u, v)
    return K, {"radius_mm": round(float(R), 4), "part": part, "centre": [round(float(q), 4) for q in c],
               "axis": [round(float(q), 6) for q in axis / np.linalg.norm(axis)]}


def arc_points(arc: Arc, n: int = 12) -> list:
    """Points along an arc from its start to its end."""
    p = arc.start - arc.centre
    out = []
    for i in range(n + 1):
        t = math.radians(arc.angle_deg) * i / n
        out.append(arc.centre + p * math.cos(t) + np.cross(arc.axis, p) * math.sin(t))
    return out


def _hub_stack(t_seat, dp, sc):
    """Metacarpal to hub: the series length, and the boss height nearest dp.hub_boss_height, that meet the rules
    (the seat is fixed on the metacarpal's inclined palmar face)."""
    r = rules(dp, sc)
    found = []
    for L in sc.lengths:
        h_lo = t_seat - L + r.engagement_min + 0.3
        h_hi = t_seat - dp.head_wall_min - 0.2
        h_b = float(np.clip(dp.hub_boss_height, max(h_lo, 0.5), h_hi))
        if h_b > h_hi or t_seat + dp.thumb_hub_height - L < r.tip_clearance_min + r.floor_min:
            continue
        try:
            st = S.solve(sc.key, [L], t_seat - h_b - 0.2, t_seat - h_b, t_seat + dp.thumb_hub_height, r, 0.0,
                         what="thumb hub screw")
        except InputError:
            continue
        found.append((abs(h_b - dp.hub_boss_height), -st.margin, st, h_b))
    if not found:
        raise InputError("digits.hub_boss_height", dp.hub_boss_height, f"no {sc.key} length fits the metacarpal's "
                         f"root over the hub (seat {t_seat:.2f} mm above it)")
    _, _, st, h_b = min(found, key=lambda f: (f[0], f[1]))
    return st, h_b


def _hub(lay: ThumbLayout, dp, sc, hw):
    """The hub's figures and its screws: metacarpal -> bosses, hub -> horn."""
    s, c, h = lay.s, lay.c, lay.sec.half
    r_cb = (sc.head_d + dp.head_clearance) / 2
    rho = dp.hub_screw_rho
    t_seat = ((rho - r_cb) * s + h) / c - dp.head_recess
    st, h_boss = _hub_stack(t_seat, dp, sc)
    down = np.array([0.0, c, -s])                     # -world z in M
    through = ["link1_palmar"]         # the root, full thickness, is the palmar half's (thumbsolids)
    for i, x in enumerate((-dp.hub_screw_x, dp.hub_screw_x)):
        base = np.array([x, rho * s, rho * c])        # on the hub plane
        seat = base + t_seat * np.array([0.0, -c, s])
        lay.extra_screws.append(ScrewAt(f"hub_s{i + 1}", "link1", sc, seat, down, st, list(through), "thumb_base",
                                        step="thumb"))
    sv = hw.abduction_servo
    horn = S.solve(sc.key, sc.lengths, dp.thumb_hub_height, dp.thumb_hub_height,
                   dp.thumb_hub_height + sv.horn_thickness_mm,
                   S.Rules(dp.horn_engagement_min, dp.tip_clearance_min, 0.0, dp.head_wall_min),
                   dp.horn_screw_recess, what="thumb horn screw")
    for i, x in enumerate((-sv.horn_screw_circle_mm, sv.horn_screw_circle_mm)):
        lay.extra_screws.append(ScrewAt(f"horn_s{i + 1}", "base", sc, np.array([x, 0.0, -horn.recess]),
                                        np.array([0.0, 0.0, -1.0]), horn, ["thumb_base"], "servo_thumb_abduction",
                                        rule="horn", step="thumb"))
    lay.hub = {"radius": dp.thumb_hub_radius, "height": dp.thumb_hub_height, "boss_h": h_boss,
               "boss_r": sc.pilot_d / 2 + dp.hub_boss_wall, "rho": rho, "x": dp.hub_screw_x, "t_seat": t_seat,
               "cb_r": r_cb, "horn_r": sv.horn_screw_circle_mm, "access_r": r_cb}


def _cable(lay: ThumbLayout, dp, hw):
    sec, s, c = lay.sec, lay.s, lay.c
    y = sec.channel_y
    corner = np.array([0.0, y, -y * s / c])                     # the axis meets the channel's line
    lay.root_arc = fillet_arc(corner, np.array([0.0, c, -s]), np.array([0.0, 0.0, 1.0]), dp.thumb_bend_radius)
    t_face = sec.half / c
    r_bore = sec.channel_d / 2
    # the fin is at least as thick across the axis as the bore's point needs, and thick enough that the horn
    # screws' access bores pass through it inside walls
    r_fin = max(r_bore + dp.chimney_wall + 0.6, lay.hub["access_r"] + dp.wall)
    lay.chimney = (t_face, t_face + dp.chimney_height, r_bore, r_fin)
    start_t = -lay.root_arc.start[1] / c
    if start_t >= lay.chimney[1] - 0.5:
        raise InputError("digits.thumb_bend_radius", dp.thumb_bend_radius, "the root's bend does not fit below the chimney's top")
    if max(p[1] for p in arc_points(lay.root_arc)) + r_bore > sec.y_s - dp.wall:
        raise InputError("digits.thumb_bend_radius", dp.thumb_bend_radius, "the root's bend leaves the palmar half")
    # link 2's bend: the channel's lines in M and D meet on the miter
    t4 = math.radians(lay.bend_deg)
    k = np.array([0.0, y, lay.z_bend + y * math.tan(t4 / 2)])
    lay.bend_arc = fillet_arc(k, np.array([0.0, 0.0, 1.0]), np.array([0.0, -math.sin(t4), math.cos(t4)]),
                              dp.thumb_bend_radius) if t4 > math.radians(1.0) else None


ROOT_WALL_MARGIN_MM = 0.05     # the root bend's wall to the palmar face and the dorsal half's cut-back wall, over
                               # digits.wall (meshing, the check's probes)
ROOT_WALL_TRIES = 6            # the channel moved in that many times at most


def root_wall(lay, n: int = 96) -> float:
    """The least wall (mm, along -Y in M) between the root bend's bore and the metacarpal's palmar face where the
    chimney fin does not cover the face: the bend comes onto the channel's line from the palmar side, so just
    past the fin its bore runs closer to the face than the channel does."""
    sec, s, c = lay.sec, lay.s, lay.c
    t_face, t_top, r_bore, r_out = lay.chimney
    axis, u = np.array([0.0, -c, s]), np.array([0.0, s, c])
    walls = []
    for p in arc_points(lay.root_arc, n):
        if p[1] - r_bore < -sec.half:
            continue                                     # the bore is out in the fin here
        q = np.array([0.0, -sec.half, p[2]])             # the face under the bore
        t, off = q @ axis, q - (q @ axis) * axis
        if t_face - 2.0 <= t <= t_top and abs(off @ u) <= r_out:
            continue                                     # the fin covers the face there
        walls.append(p[1] - r_bore + sec.half)
    return min(walls, default=math.inf)


def thumb_plan(design, params, hw, dp, _depth: int = 0) -> ThumbLayout:
    dp.check()
    th = design.thumb
    if not 0.0 < th.theta_2t <= dp.theta_2t_max_deg:
        raise InputError("thumb.theta_2t", th.theta_2t, f"must be in 0..{dp.theta_2t_max_deg:g} deg: the chimney "
                         f"prints tilted by theta_2t from vertical (digits.theta_2t_max_deg)")
    if not 0.0 <= th.theta_4t < 60.0:
        raise InputError("thumb.theta_4t", th.theta_4t, "must be in 0..60 deg for a bent link 2")
    sc, ts = screw(dp.thumb_screw), screw(dp.finger_screw)
    sec = digit_section(params.thumb_thickness, params.thumb_width, dp.split_y_thumb, dp, params, hw, sc, what="thumb")
    mats = flexure_materials()
    j = make_joint("flexion", th.l_1t, dp.gap_thumb, design.joint_ranges.thumb_flexion[1], params, dp, sec.t_tpu,
                   mats.pet_strain_limit, sec.t_pet)
    z_b = th.l_1t + th.l_2t
    t2 = math.radians(th.theta_2t)
    lay = ThumbLayout(sec, {"flexion": j}, {"link1": Link("link1", -1000.0, j.lo, None, j),
                                             "link2": Link("link2", j.hi, z_b, j, None)}, z_b + th.l_3t, 0.0, sc)
    lay.M = metacarpal_frame(design, open_abduction(design))
    lay.MD = translate((0, 0, z_b)) @ rot_x(th.theta_4t)
    lay.bend_deg = th.theta_4t
    lay.s, lay.c, lay.z_bend = math.sin(t2), math.cos(t2), z_b
    _hub(lay, dp, sc, hw)
    _cable(lay, dp, hw)
    short = dp.wall + ROOT_WALL_MARGIN_MM - root_wall(lay)
    if short > 1e-6:       # the root's bend runs closer under the palmar face than the channel: move the channel in
        if _depth >= ROOT_WALL_TRIES:
            raise InputError("thumb.theta_2t", th.theta_2t, f"the cable's bend from the abduction axis into the "
                             f"metacarpal leaves less than digits.wall = {dp.wall:g} mm under its palmar face")
        return thumb_plan(design, params.with_(cable_wall=params.cable_wall + short), hw, dp, _depth + 1)
    _clamps(lay, dp, sc, th)
    need = tendon_need(dp, lay.L, dp.palm_route_length)
    z_min = (lay.bend_arc.end[2] - z_b) / math.cos(math.radians(th.theta_4t)) + 1.0 if lay.bend_arc is not None else 1.0
    # printed on its side: no side chamfers (they would face the bed), the cap's cavity square there too
    lay.tip = tip_plan(sec, dp.with_(tip_wall=dp.thumb_tip_wall, tip_chamfer_side=0.0), ts, th.l_3t, lambda y: max(0.0, -y * math.tan(math.radians(th.theta_4t) / 2)) + z_min,
                       need, what="thumb.l_3t")
    lay.entry_radius = dp.entry_radius_d * hw.cable_diameter_mm
    return lay


def _clamps(lay: ThumbLayout, dp, sc, th):
    """Clamp screws (along -Y from the dorsal face): one pair in the metacarpal's strip, one in link 2's straight
    part. A flat metacarpal's dorsal face dips under the hub plane (trimmed there): a link 1 head then sits in a
    spot face on it, no lower than the lowest seat a series length fits, and where ``sc`` finds no room there the
    next of ``dp.thumb_screw_fallbacks`` (a smaller screw) is taken."""
    reach = max(float(s.seat[2]) for s in lay.extra_screws if s.id.startswith("hub")) + lay.hub["cb_r"]
    z0 = reach + dp.thumb_strip_start
    lay.strip_z = (z0, lay.z_bend - 1.0)
    j = lay.joints["flexion"]
    lim2 = lay.z_bend - lay.sec.half * math.tan(math.radians(th.theta_4t) / 2)
    for link, zr, param, keys in (("link1", (z0, j.lo), "thumb.l_1t", (sc.key, *dp.thumb_screw_fallbacks)),
                                  ("link2", (j.hi, lim2), "thumb.l_2t", (sc.key,))):
        pair = None
        for key in keys:
            pair = _clamp_pair(lay, dp, sc if key == sc.key else screw(key), link, zr, th)
            if pair:
                break
        if not pair:
            raise InputError(param, None, f"no room for the thumb's {link} clamp screws ({', '.join(keys)})")
        lay.screws += pair


def _clamp_pair(lay, dp, sc, link, zr, th) -> list | None:
    """The pair of ``sc`` clamp screws in ``link`` within ``zr`` (see :func:`_clamps`), or None."""
    sec = lay.sec
    st = _seat_stack(sec, dp, sc, sec.half)          # the head on the dorsal face
    margin, r_spot, tan2 = sc.clear_d / 2 + dp.wall, spot_face_radius(sc, dp), math.tan(math.radians(th.theta_2t))
    if link == "link1":
        zr = (max(zr[0], _lowest_seat(sec, dp, sc) / tan2 + r_spot - margin), zr[1])
    win = screw_window(lay, link, st, sc.pilot_d / 2, margin, dp, cone=0.0, z_range=zr)
    if win is None:
        return None
    z = 0.5 * (win[0] + win[1])
    y_seat = min(sec.half, (z - r_spot) * tan2) if link == "link1" else sec.half
    try:
        st_z = st if y_seat >= sec.half else _seat_stack(sec, dp, sc, y_seat)
    except InputError:
        return None
    if y_seat < sec.half and y_seat - st_z.pilot_bottom < max(lay.low(link, zz) for zz in (z - r_spot, z, z + r_spot)) + dp.floor_min - 1e-6:
        return None                  # a lowered seat's pilot would leave less than the floor over the palmar face
    return [ScrewAt(f"{link}_s{i + 1}", link, sc, np.array([x, y_seat, z]), DOWN.copy(), st_z,
                    [f"{link}_dorsal", "flexure", "pet"], f"{link}_palmar", step="thumb")
            for i, x in enumerate((-sec.screw_x, sec.screw_x))]


SEAT_STEP_MM = 0.05     # the search step of a clamp head's lowest seat below the dorsal face


def _seat_stack(sec, dp, sc, y_seat):
    """The clamp screw's stack with its head at height ``y_seat`` (metacarpal frame; the dorsal face is sec.half)."""
    return S.solve(sc.key, sc.lengths, y_seat - sec.pocket_top, y_seat - sec.y_s, y_seat + sec.half, rules(dp, sc),
                   0.0, what="thumb clamp screw")


def _lowest_seat(sec, dp, sc) -> float:
    """The lowest head height (from the pocket's top plus the head wall up to the dorsal face) a stack fits at."""
    y = sec.pocket_top + dp.head_wall_min
    while y < sec.half:
        try:
            _seat_stack(sec, dp, sc, y)
            return y
        except InputError:
            y += SEAT_STEP_MM
    return sec.half


def spot_face_radius(sc, dp) -> float:
    """The spot face a clamp head gets where it sits below the dorsal face (the hub-plane face of a flat thumb)."""
    return sc.head_d / 2 + dp.thumb_spot_face_margin


def dorsal_feather_z(lay, dp) -> tuple[float, float]:
    """(z_outer, z_roof): the metacarpal's dorsal half, trimmed at the hub plane (y = z tan theta_2t in the
    metacarpal frame), is thinner than ``dp.wall`` over its mating face below z_outer and over the strip's pocket
    below z_roof; it is cut back square there (a flat thumb's; a steep one's lie below the half's start)."""
    cot, w = lay.c / lay.s, dp.wall + ROOT_WALL_MARGIN_MM
    return (lay.sec.y_s + w) * cot, (lay.sec.pocket_top + w) * cot


def thumb_interface(design, params=None, hw=None, dp=None) -> dict:
    """The hub (radius, height), the chimney's top (world, open pose) and the swept envelope near the axis:
    the height of the root's top within radius r of the axis, for r from the axis out past the hub."""
    params = PartParams() if params is None else params
    hw = load_hardware() if hw is None else hw
    dp = DigitParams() if dp is None else dp
    lay = thumb_plan(design, params, hw, dp)
    h, s, c = lay.sec.half, lay.s, lay.c
    t_top = lay.chimney[1]
    heads = [(math.hypot(dp.hub_screw_rho, dp.hub_screw_x) - lay.hub["cb_r"], lay.hub["t_seat"] + lay.clamp.head_h)]

    def z_top(r):
        z = (r * s + h) / c
        z = max(z, t_top) if r >= 0 else z
        return max([z] + [zz for rr, zz in heads if r >= rr])
    rs = np.round(np.arange(0.0, dp.thumb_hub_radius + 6.01, 0.5), 3)
    r_notch = dp.thumb_hub_radius + 1.5
    return {"hub_radius_mm": dp.thumb_hub_radius, "hub_height_mm": dp.thumb_hub_height, "hub_top_z_mm": 0.0,
            "chimney_top": [0.0, 0.0, round(t_top, 4)], "chimney_outer_radius_mm": lay.chimney[3],
            "cable_axis": [0.0, 0.0, 1.0], "moment_arm_mm": round(lay.sec.arm, 6), "envelope": [[float(r), round(z_top(r), 4)] for r in rs],
            "notch_radius_mm": r_notch, "notch_top_z_mm": round(z_top(r_notch + 1.5), 4),
            "guide_z_mm": round(max(t_top, z_top(r_notch + 1.5)) + 1.5, 4),
            "metacarpal_frame": lay.M.round(9).tolist(), "theta_2t_max_deg": dp.theta_2t_max_deg}
