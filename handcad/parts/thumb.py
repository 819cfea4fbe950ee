"""Thumb: hub on the abduction horn, metacarpal at theta_2t, one flexure joint, a rigid piece bent at theta_4t.

The thumb is built in its metacarpal frame M (same convention as a finger's
local frame): origin at the thumb base (world origin), X = the flexion axis
(u x z, u the thumb-plane azimuth), Z along the metacarpal (theta_2t above
horizontal), Y dorsal (away from the flexion side). The flexion joint is at
z = l_1t; link 2 runs l_2t along Z, bends by theta_4t towards -Y, then l_3t to
the tip. The metacarpal halves are trimmed by the world plane z = 0, where
they sit on the hub; the hub (z in [-hub, 0]) is screwed to the abduction horn.
The cable comes in down the abduction axis (world z) into a chimney on the
metacarpal's palmar face and bends into the channel (:func:`thumb_root`):
abduction turns the thumb about the cable's own line and does not change its length.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from handcad.core.errors import InputError
from handcad.design.poses import metacarpal_frame, open_abduction
from handcad.parts.digits.shapes import teardrop
from handcad.parts.finger import BED_DORSAL, link_geom, shell_halves
from handcad.parts.flexure import strip_shape, strip_volume
from handcad.parts.geometry import box, cut, cylinder, on_bed, prism_x, prism_y, prism_z, transform
from handcad.parts.part import Part
from handcad.parts.pet import pet_outline, pet_shape

TRIM_SIZE = 1000.0   # half-space tools, mm (larger than any hand)
# the thumb's links print on their side face x = -width/2 (local x up): each half's profile (link 2 bent, the
# metacarpal trimmed by the hub plane, which contains the x direction) is a prism along x, so it stands as a
# flat extrusion with nothing overhanging; the bores across it are teardrops (side_print_tools, mouth_tool)
# and the pocket-wide feather cuts at the root step out at POCKET_CHAMFER_DEG (feather_cuts).
BED_SIDE = np.array([[0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
PRINT_UP_SIDE = tuple(float(v) for v in BED_SIDE[2, :3])    # the local direction BED_SIDE turns to print-up (+x)
POCKET_CHAMFER_DEG = 35.0   # the strip pocket's up wall from the vertical, printed on the side (PrusaSlicer put 0.2 g of
                            # support under 45 deg and 0.07 g under 40 deg, none under 35)


MOUTH_FLARE_DEG = 80.0      # the chimney's mouth opens by this much: a cable arriving at least ENTRY_MIN_ANGLE_DEG (15 deg)
                            # above its top face turns at most 75 deg over it
MOUTH_STEPS = 8             # sections of the mouth's radiused wall


@dataclass(frozen=True)
class Root:
    """The thumb cable's way in along the abduction axis (metacarpal frame at the open abduction; the world
    z axis is ``axis_point``): into the mouth on the chimney's top at world height ``t_top``, down the axis
    and round ``arc`` (radius params.cable_bend_d cable diameters) into the channel. Abducting turns the
    thumb about the cable's own line, so its length does not change; the chimney is a fin across the
    metacarpal's palmar face around the axis (full width: the link prints on its side)."""
    s: float                # sin, cos theta_2t
    c: float
    t_face: float           # where the axis leaves the palmar face
    t_top: float            # the chimney's top: the mouth (the route's entry point)
    r_bore: float
    r_out: float            # the fin's half thickness across the axis
    mouth_r: float          # the mouth's wall radius
    arc: object             # handcad.parts.digits.thumbplan.Arc: axis -> channel

    def axis_point(self, t) -> np.ndarray:
        return np.array([0.0, -self.c * t, self.s * t])

    @property
    def down(self) -> np.ndarray:
        """-world z in the metacarpal frame: the cable's way in."""
        return np.array([0.0, self.c, -self.s])

    def mouth_depth(self) -> float:
        return self.mouth_r * math.sin(math.radians(MOUTH_FLARE_DEG))

    def path(self, n_arc: int = 12) -> list:
        """The cable's line (metacarpal frame) from the mouth to the arc's end, where the channel takes over."""
        from handcad.parts.digits.thumbplan import arc_points
        return [self.axis_point(self.t_top)] + arc_points(self.arc, n_arc)

    def fin_yz(self) -> list:
        """The chimney's side profile (y, z): the axis from 2 mm inside the palmar face to the top, +-r_out across it."""
        u = np.array([0.0, self.s, self.c])
        q = [self.axis_point(t) + k * self.r_out * u for t, k in ((self.t_face - 2.0, -1), (self.t_top, -1),
                                                                  (self.t_top, 1), (self.t_face - 2.0, 1))]
        return [(float(p[1]), float(p[2])) for p in q]


def thumb_root(design, g, params, cable_d: float) -> Root:
    """The cable's way in through the abduction axis (see :class:`Root`). The chimney rises
    params.thumb_chimney_height above the palmar face, or more where the root's bend needs it (steep metacarpals:
    the bend turns 90 deg + theta_2t)."""
    from handcad.parts.digits.thumbplan import arc_points, fillet_arc
    t2 = math.radians(design.thumb.theta_2t)
    s, c = math.sin(t2), math.cos(t2)
    R = params.cable_bend_d * cable_d
    y = g.channel_y
    arc = fillet_arc(np.array([0.0, y, -y * s / c]), np.array([0.0, c, -s]), np.array([0.0, 0.0, 1.0]), R)
    r_b = g.channel_diameter / 2
    mouth_top = r_b + R * (1.0 - math.cos(math.radians(MOUTH_FLARE_DEG)))
    t_face = g.half / c
    start_t = -float(arc.start[1]) / c
    depth = R * math.sin(math.radians(MOUTH_FLARE_DEG))
    t_top = max(t_face + params.thumb_chimney_height, start_t + depth + 0.5)
    root = Root(s, c, t_face, t_top, r_b, mouth_top + params.thumb_chimney_wall, R, arc)
    y_max = max(float(p[1]) for p in arc_points(arc)) + r_b
    if y_max > -(g.strip_thickness / 2 + params.cable_wall):
        raise InputError("params.cable_bend_d", params.cable_bend_d, f"the thumb root's bend (radius {R:.2f} mm) "
                         f"reaches y = {y_max:.2f} mm, into the strip's pocket")
    if float(root.axis_point(t_top)[2]) + root.r_out * c >= 0.5 * design.thumb.l_1t:
        raise InputError("thumb.theta_2t", design.thumb.theta_2t, f"the chimney on the abduction axis (top "
                         f"{t_top:.1f} mm above the hub) reaches past the flexure strip's start on the metacarpal")
    return root


def thumb_geom(design, params, hw):
    """The thumb's section: its one cable channel as far palmar as the 0.8 mm wall allows (``channel_y_base``),
    the largest moment arm about its flexion joint the section has (a precision grasp's pad force is the thumb's
    tendon tension times it)."""
    g = link_geom(params.thumb_thickness, params.thumb_width, (design.joint_ranges.thumb_flexion[1],),
                  params, hw, thinned=False, field="params.thumb_width")
    return replace(g, channel_y=g.channel_y_base)


def bent_profiles(g, j, lb, l3, bend_deg):
    """(palmar, dorsal, miter_z, tip): (y, z) side profiles of link 2, from joint j straight to the bend
    at lb, then l3 at bend_deg towards -y (metacarpal frame)."""
    h = g.half
    b = math.radians(bend_deg)
    e = np.array([-math.sin(b), math.cos(b)])            # (y, z) direction after the bend
    nA, nB = np.array([-1.0, 0.0]), np.array([-math.cos(b), -math.sin(b)])   # palmar normals
    B = np.array([0.0, lb])
    tip = B + l3 * e
    miter = h * (nA + nB) / (1.0 + math.cos(b))
    z0 = j + g.gap / 2
    palmar = [(0.0, z0), tuple(B), tuple(tip), tuple(tip + h * nB), tuple(B + miter), (-h, z0 + g.wedge(0))]
    dorsal = [(0.0, z0), (h, z0), tuple(B - miter), tuple(tip - h * nB), tuple(tip), tuple(B)]
    return palmar, dorsal, (B + miter)[1], tip


def _bent_halves(g, j, lb, l3, bend_deg):
    """(palmar, dorsal) prisms of link 2 (see :func:`bent_profiles`), the miter's z and the tip."""
    palmar, dorsal, miter_z, tip = bent_profiles(g, j, lb, l3, bend_deg)
    w2 = g.width / 2
    return prism_x(palmar, -w2, w2), prism_x(dorsal, -w2, w2), miter_z, tip


def side_pieces(design, g, way_in: Root | None = None):
    """Convex (y, z) side outlines in the metacarpal frame: [metacarpal (, its chimney)], [link 2 before, after
    the bend].

    The metacarpal is given from its root below the hub plane (the part is trimmed at world z = 0); the
    chimney (:class:`Root`) where ``way_in`` is given.
    """
    th = design.thumb
    h = g.half
    j, lb = th.l_1t, th.l_1t + th.l_2t
    root = -h / math.tan(math.radians(th.theta_2t)) - h
    zb = j - g.gap / 2
    meta = np.array([(h, root), (h, zb), (0.0, zb), (-h, zb - g.wedge(0)), (-h, root)])
    palmar, dorsal, _, _ = bent_profiles(g, j, lb, th.l_3t, th.theta_4t)
    P, D = np.array(palmar), np.array(dorsal)
    before = np.vstack([P[[0, 1, 4, 5]], D[[0, 1, 2, 5]]])
    after = np.vstack([P[[1, 2, 3, 4]], D[[2, 3, 4, 5]]])
    return [meta] + ([np.array(way_in.fin_yz())] if way_in is not None else []), [before, after]


def feather_cuts(g, theta_2t_deg, wall):
    """(palmar, dorsal) tools (metacarpal frame) that cut back the feather edges the hub-plane trim leaves.

    The trim plane (world z = 0) is ``z = y cot(theta_2t)`` in the metacarpal frame. Where a face
    y = c with material on its +y side runs into it (the palmar outer face, the channel's roof, the
    dorsal mating face, the dorsal pocket's floor), the two meet at theta_2t: a knife edge. Each is
    cut back square (normal to the metacarpal) at z = (c + wall) cot(theta_2t), where the wedge
    between them is ``wall`` thick; across the pocket width for the pocket's faces, across the
    link for the outer ones. Returns also the largest cut-back z.
    """
    cot = 1.0 / math.tan(math.radians(theta_2t_deg))
    h, over = g.half, 1.0
    w2, p2 = g.width / 2 + over, g.pocket_width / 2

    def tip(c, x_half, y0):
        return box(-x_half, x_half, y0, TRIM_SIZE, -TRIM_SIZE, (c + wall) * cot)

    def step(c, c_outer, y0):
        """A pocket-wide cut above a link-wide one (cut back at ``c_outer``): its +x wall (print-up, the link on
        its side) slopes out at POCKET_CHAMFER_DEG from the vertical down to the wide cut, not a ceiling."""
        z1, z0 = (c + wall) * cot, (c_outer + wall) * cot
        x_lo = p2 + max(z1 - z0, 0.0) / math.tan(math.radians(POCKET_CHAMFER_DEG))
        pts = [(-p2, -TRIM_SIZE), (-p2, z1), (p2, z1), (x_lo, z0), (x_lo, -TRIM_SIZE)]
        return prism_y(pts, y0, TRIM_SIZE)

    floor = g.strip_thickness / 2 + g.pet_thickness          # dorsal pocket floor
    roof = g.channel_y + g.channel_diameter / 2              # palmar channel's roof
    palmar = [tip(-h, w2, -h - over), step(roof, -h, g.channel_y)]   # from the channel axis: no cusp beside it
    dorsal = [tip(0.0, w2, -over), step(floor, 0.0, -over)]
    return palmar, dorsal, max(floor, roof, 0.0) * cot + wall * cot


def hub_radius(design, params, hw) -> float:
    """Radius of the thumb base hub: the metacarpal's footprint on the hub plane z = 0 plus
    params.thumb_clearance, capped at params.thumb_hub_radius_max (a flat metacarpal overhangs it)."""
    g = thumb_geom(design, params, hw)
    t2 = math.radians(design.thumb.theta_2t)
    reach = g.half / math.tan(t2) + g.half / math.sin(t2)
    return min(math.hypot(g.width / 2, reach) + params.thumb_clearance, params.thumb_hub_radius_max)


def build_thumb(design, params, hw) -> list[Part]:
    """The thumb's parts: the hub on the abduction horn, the metacarpal with its chimney on the abduction axis
    (the cable's entry, :func:`thumb_root`), link 2, the strip and the PET."""
    th = design.thumb
    g = thumb_geom(design, params, hw)
    j, lb = th.l_1t, th.l_1t + th.l_2t
    if th.l_2t <= g.gap / 2 + g.wedge(0) + params.tip_wall + g.screw_clearance:
        raise InputError("thumb.l_2t", th.l_2t, f"must exceed {g.gap / 2 + g.wedge(0) + params.tip_wall + g.screw_clearance:.1f} mm")
    if not 0.0 <= th.theta_4t < 90.0:
        raise InputError("thumb.theta_4t", th.theta_4t, "must be in 0..90 deg for a printable bent link")
    if not 5.0 <= th.theta_2t <= 85.0:
        raise InputError("thumb.theta_2t", th.theta_2t, "must be in 5..85 deg (metacarpal rising from the hub)")
    M = metacarpal_frame(design, open_abduction(design))
    inv = np.linalg.inv(M)
    keep_up = box(-TRIM_SIZE, TRIM_SIZE, -TRIM_SIZE, TRIM_SIZE, 0.0, TRIM_SIZE)
    z_strip0, z_strip1 = 0.5 * j, lb - params.tip_wall        # the flexure strip's ends
    root = thumb_root(design, g, params, hw.cable_diameter_mm)
    meta_pal, meta_dor = _metacarpal_halves(design, g, params, root)
    parts_local = {"thumb_link1_palmar": meta_pal, "thumb_link1_dorsal": meta_dor}
    parts_local["thumb_link2_palmar"], parts_local["thumb_link2_dorsal"] = _link2_halves(g, params, j, lb, th)
    meta = {"thickness_mm": g.thickness, "width_mm": g.width, "l_1t_mm": th.l_1t, "l_2t_mm": th.l_2t,
            "l_3t_mm": th.l_3t, "theta_2t_deg": th.theta_2t, "theta_4t_deg": th.theta_4t,
            "joint_gap_mm": g.gap, "channel_diameter_mm": g.channel_diameter,
            "cable_moment_arm_mm": -g.channel_y, "wedge_half_angle_deg": list(g.wedge_deg),
            "open_abduction_deg": open_abduction(design)}
    path = [(M @ np.append(p, 1.0))[:3] for p in root.path()] + [(M @ np.array([0.0, g.channel_y, j - g.gap / 2, 1.0]))[:3]]
    entry = {"cable_entry_mm": [round(float(v), 6) for v in path[0]], "chimney_top_mm": root.t_top,
             "chimney_radius_mm": root.r_out, "mouth_radius_mm": root.mouth_r, "root_bend_radius_mm": float(np.linalg.norm(root.arc.start - root.arc.centre)),
             "root_bend_deg": float(root.arc.angle_deg), "cable_diameter_mm": hw.cable_diameter_mm}
    # the cable's line from the mouth down the axis, round the root's bend and up the channel to the joint: the
    # cable_channel check sweeps a cable along it through the palmar half
    channels = [{"name": "thumb cable: mouth, abduction axis, root bend, channel",
                 "points": [[round(float(v), 6) for v in p] for p in path],
                 "diameter_mm": hw.cable_diameter_mm, "clearance_mm": 0.3, "channel_mm": g.channel_diameter}]
    # link 2 is bent: it is convex on each side of the bend's bisector plane (for swept-volume tests)
    b = math.radians(th.theta_4t)
    n_loc = np.array([0.0, -math.sin(b), 1.0 + math.cos(b)])
    split = [((M @ np.array([0.0, 0.0, lb, 1.0]))[:3].tolist(), (M[:3, :3] @ (n_loc / np.linalg.norm(n_loc))).tolist())]
    parts = []
    for name, shape in parts_local.items():
        w = transform(shape, M)
        if name.startswith("thumb_link1"):
            w = cut(w.intersect(keep_up))
        body = name.rsplit("_", 1)[0]
        bed = BED_SIDE
        extra = {"convex_split": split} if body == "thumb_link2" else {}
        fast = {hw.finger_screw.key: 2} if name.endswith("palmar") else {}   # the palmar half is tapped
        if name == "thumb_link1_palmar":
            extra = dict(entry, channels=channels)
        parts.append(Part(name, "thumb", "pla", 1, w, body, on_bed(w, inv, bed),
                          dict(meta, screw=hw.finger_screw.key, fasteners=fast, **extra)))
    # hub on the horn: covers the metacarpal root footprint (up to params.thumb_hub_radius_max)
    r_hub = hub_radius(design, params, hw)
    sv = hw.abduction_servo
    hub = cylinder(r_hub, (0, 0, -params.thumb_hub_height), (0, 0, 0))
    hub = cut(hub, cylinder(g.screw_clearance / 2, (0, 0, -TRIM_SIZE), (0, 0, TRIM_SIZE)),
              *[cylinder(g.screw_clearance / 2, (s * sv.horn_screw_circle_mm, 0, -TRIM_SIZE), (s * sv.horn_screw_circle_mm, 0, TRIM_SIZE))
                for s in (-1, 1)])
    parts.append(Part("thumb_base", "thumb", "pla", 1, hub, "thumb_base", on_bed(hub, np.eye(4), np.eye(4)),
                      dict(meta, hub_radius_mm=r_hub, hub_height_mm=params.thumb_hub_height,
                           fasteners={hw.finger_screw.key: 2, "servo_horn": 1})))
    # strip and PET across the flexion joint
    strip = strip_shape(g.strip_width, g.strip_thickness, z_strip0, z_strip1, j, g.gap, None)
    vol = strip_volume(g.strip_width, g.strip_thickness, z_strip1 - z_strip0, g.gap, None)
    w = transform(strip, M)
    parts.append(Part("thumb_flexure", "flexure", "tpu", 1, w, "thumb_link1", on_bed(w, inv, BED_DORSAL),
                      dict(meta, strip_width_mm=g.strip_width, strip_thickness_mm=g.strip_thickness,
                           strip_length_mm=z_strip1 - z_strip0, volume_mm3=vol, joints_z_mm=[j],
                           distal_section_mm2=g.strip_width * g.strip_thickness, deformable="moves with link1")))
    pet = transform(pet_shape(g.strip_width, g.pet_thickness, g.strip_thickness / 2, z_strip0, z_strip1), M)
    parts.append(Part("thumb_pet", "pet_insert", "pet", 1, pet, "thumb_link1", on_bed(pet, inv, BED_DORSAL),
                      dict(meta, sheet_thickness_mm=g.pet_thickness), outline=pet_outline(g.strip_width, z_strip0, z_strip1)))
    return parts


def _metacarpal_halves(design, g, params, root: Root):
    """(palmar, dorsal) halves of the metacarpal (link 1, metacarpal frame): from below the hub plane to the
    flexion joint; the palmar half carries the chimney and the cable's way in (:class:`Root`): the radiused
    mouth, the bore down the abduction axis, the root's bend and the channel from there; the hub-plane trim's
    feather edges cut back."""
    from handcad.parts.digits.shapes import arc_sweep
    th = design.thumb
    j = th.l_1t
    over = 1.0
    root_z = -g.half / math.tan(math.radians(th.theta_2t)) - g.half
    z_strip0 = 0.5 * j
    screw_z = 0.5 * (z_strip0 + j - g.gap / 2 - g.wedge(0))
    a = root.arc
    meta_pal, meta_dor = shell_halves(g, root_z, j, None, 0, None, None, screw_z, channel_up=PRINT_UP_SIDE,
                                      channel_start=float(a.end[2]))
    fc_pal, fc_dor, z_feather = feather_cuts(g, th.theta_2t, params.thumb_trim_wall)
    if z_feather >= z_strip0:
        raise InputError("thumb.theta_2t", th.theta_2t, f"metacarpal too flat: its feather edges on the hub plane "
                         f"are cut back to z = {z_feather:.1f} mm, past the flexure strip's start at {z_strip0:.1f} mm")
    w2 = g.width / 2
    fin = prism_x(root.fin_yz(), -w2, w2).intersect(
        box(-w2 - over, w2 + over, -TRIM_SIZE, -(g.strip_thickness / 2 + params.cable_wall), -TRIM_SIZE, TRIM_SIZE))
    up = np.asarray(PRINT_UP_SIDE, float)
    tools = [mouth_tool(root, up),
             teardrop(root.r_bore, root.axis_point(root.t_top - root.mouth_depth() + 0.3), a.start, up),
             arc_sweep(root.r_bore, a.centre, a.axis, a.start, a.angle_deg, up),
             teardrop(g.channel_diameter / 2, a.end, (0.0, g.channel_y, j + over), up)]
    side_p, side_d = side_print_tools(g, root_z - over, j, screw_z)
    return (cut(meta_pal.fuse(fin).clean(), *tools, *fc_pal, *side_p),
            cut(meta_dor, *fc_dor, *side_d))


def mouth_tool(root: Root, up):
    """The chimney's mouth: its wall an arc of ``root.mouth_r`` tangent to the axis bore, opening by
    :data:`MOUTH_FLARE_DEG` at the top face; teardrop sections pointing up (the axis lies level in print)."""
    from handcad.parts.digits.shapes import radiused_mouth
    return radiused_mouth(root.axis_point(root.t_top), root.down, root.r_bore, root.mouth_r, MOUTH_FLARE_DEG, up,
                          MOUTH_STEPS)


def side_print_tools(g, z0, z1, screw_z):
    """What a thumb link half printed on its side (BED_SIDE) needs besides its pocket and channel: the
    clamping screws' bores as teardrops pointing up (+x), and each strip pocket's up wall opened at :data:`POCKET_CHAMFER_DEG` to
    the mating face (a flat ceiling there would hang over the strip's half thickness, and the PET's)."""
    h, over, p2, t2 = g.half, 1.0, g.pocket_width / 2, g.strip_thickness / 2
    td = t2 + g.pet_thickness                                 # the dorsal pocket's depth
    k = math.tan(math.radians(POCKET_CHAMFER_DEG))            # the wall's run across per mm of height
    pal = [prism_z([(p2 - 0.01, -t2 - 0.01 * k), (p2 + (t2 + over) / k, over), (p2 - 0.01, over)], z0, z1)]
    dor = [prism_z([(p2 - 0.01, td + 0.01 * k), (p2 + (td + over) / k, -over), (p2 - 0.01, -over)], z0, z1)]
    for sx in (-g.screw_x, g.screw_x):
        pal.append(teardrop(g.screw_tap / 2, (sx, -h + g.screw_floor, screw_z), (sx, over, screw_z), PRINT_UP_SIDE))
        dor.append(teardrop(g.screw_clearance / 2, (sx, -over, screw_z), (sx, h + over, screw_z), PRINT_UP_SIDE))
    return pal, dor


def _link2_halves(g, params, j, lb, th):
    """(palmar, dorsal) halves of link 2 (proximal + distal, one rigid piece bent at theta_4t; metacarpal
    frame): the strip pocket, the cable channel to the tip anchor and the clamping screws."""
    h, over = g.half, 1.0
    pal, dor, miter_z, tip = _bent_halves(g, j, lb, th.l_3t, th.theta_4t)
    p2 = g.pocket_width / 2
    z_strip1 = lb - params.tip_wall
    za, pa = j + g.gap / 2, j + g.gap / 2 + g.wedge(0)
    zc = 0.5 * (pa + miter_z)
    t2 = g.strip_thickness / 2
    side_p, side_d = side_print_tools(g, za - over, z_strip1, zc)
    tools_p = [box(-p2, p2, -t2, over, za - over, z_strip1), *side_p,
               teardrop(g.channel_diameter / 2, (0, g.channel_y, za - over), (0, g.channel_y, zc), PRINT_UP_SIDE),
               teardrop(g.anchor_diameter / 2, (0, -h - over, zc), (0, g.channel_y, zc), PRINT_UP_SIDE)]   # into the channel, short of the strip pocket
    tools_d = [box(-p2, p2, -over, t2 + g.pet_thickness, za - over, z_strip1), *side_d]
    return cut(pal, *tools_p), cut(dor, *tools_d)
