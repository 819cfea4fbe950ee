"""Thumb: hub on the abduction horn, metacarpal at theta_2t, one flexure joint, a rigid piece bent at theta_4t.

The thumb is built in its metacarpal frame M (same convention as a finger's
local frame): origin at the thumb base (world origin), X = the flexion axis
(u x z, u the thumb-plane azimuth), Z along the metacarpal (theta_2t above
horizontal), Y dorsal (away from the flexion side). The flexion joint is at
z = l_1t; link 2 runs l_2t along Z, bends by theta_4t towards -Y, then l_3t to
the tip. The metacarpal halves are trimmed by the world plane z = 0, where
they sit on the hub; the hub (z in [-hub, 0]) is screwed to the abduction horn.
"""
from __future__ import annotations

import math
from dataclasses import replace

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
# flat extrusion with nothing overhanging; the bores across it are teardrops (side_print_tools, entry_tools)
# and the pocket-wide feather cuts at the root step out at POCKET_CHAMFER_DEG (feather_cuts).
BED_SIDE = np.array([[0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
PRINT_UP_SIDE = tuple(float(v) for v in BED_SIDE[2, :3])    # the local direction BED_SIDE turns to print-up (+x)
ENTRY_STEEP_DEG = 30.0      # a cable entry bore steeper than this (from the horizontal, printed) is round
ENTRY_TIP_DEG = 25.0        # ... and ends in a cone of this half-angle
POCKET_CHAMFER_DEG = 35.0   # the strip pocket's up wall from the vertical, printed on the side (PrusaSlicer put 0.2 g of
                            # support under 45 deg and 0.07 g under 40 deg, none under 35)


def entry_local(design, g, entry_x: float = 0.0, side: int = 0) -> np.ndarray:
    """The cable's entry into the metacarpal (metacarpal frame, homogeneous), a quarter of l_1t up the link:
    side 0 on the palmar face, ``entry_x`` across it; side +-1 on the side face at x = +-width/2, level with
    the channel (a cable arriving from beside a flat metacarpal). The hole runs from there to the channel."""
    z = 0.25 * design.thumb.l_1t
    if side:
        return np.array([side * g.width / 2, g.channel_y, z, 1.0])
    return np.array([entry_x, -g.half, z, 1.0])


def entry_normal(g, side: int = 0) -> np.ndarray:
    """Outward normal (metacarpal frame) of the face the entry is on."""
    return np.array([float(side), 0.0, 0.0]) if side else np.array([0.0, -1.0, 0.0])


def entry_x_max(g, params) -> float:
    """Largest |entry_x|: the entry hole keeps params.screw_edge_wall to the metacarpal's side."""
    return max(0.0, g.width / 2 - params.anchor_diameter / 2 - params.screw_edge_wall)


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


def side_pieces(design, g):
    """Convex (y, z) side outlines in the metacarpal frame: [metacarpal], [link 2 before, after the bend].

    The metacarpal is given from its root below the hub plane (the part is trimmed at world z = 0).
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
    return [meta], [before, after]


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


def build_thumb(design, params, hw, entry_x: float = 0.0, entry_side: int = 0) -> list[Part]:
    """The thumb's parts; ``entry_x``, ``entry_side``: where the cable enters the metacarpal (see
    entry_local), chosen by the palm's cable routing."""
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
    meta_pal, meta_dor = _metacarpal_halves(design, g, params, entry_x, entry_side)
    parts_local = {"thumb_link1_palmar": meta_pal, "thumb_link1_dorsal": meta_dor}
    parts_local["thumb_link2_palmar"], parts_local["thumb_link2_dorsal"] = _link2_halves(g, params, j, lb, th)
    meta = {"thickness_mm": g.thickness, "width_mm": g.width, "l_1t_mm": th.l_1t, "l_2t_mm": th.l_2t,
            "l_3t_mm": th.l_3t, "theta_2t_deg": th.theta_2t, "theta_4t_deg": th.theta_4t,
            "joint_gap_mm": g.gap, "channel_diameter_mm": g.channel_diameter,
            "cable_moment_arm_mm": -g.channel_y, "wedge_half_angle_deg": list(g.wedge_deg),
            "open_abduction_deg": open_abduction(design), "cable_entry_x_mm": entry_x,
            "cable_entry_side": entry_side}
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


def _metacarpal_halves(design, g, params, entry_x: float, entry_side: int):
    """(palmar, dorsal) halves of the metacarpal (link 1, metacarpal frame): from below the hub plane to the
    flexion joint, the cable's entry hole in the palmar half, the hub-plane trim's feather edges cut back."""
    th = design.thumb
    j = th.l_1t
    h, over = g.half, 1.0
    root = -h / math.tan(math.radians(th.theta_2t)) - h
    z_strip0 = 0.5 * j
    screw_z = 0.5 * (z_strip0 + j - g.gap / 2 - g.wedge(0))
    meta_pal, meta_dor = shell_halves(g, root, j, None, 0, None, None, screw_z, channel_up=PRINT_UP_SIDE)
    e = entry_local(design, g, entry_x, entry_side)[:3]
    if abs(entry_x) > entry_x_max(g, params) + 1e-9:
        raise InputError("thumb entry_x", entry_x, f"must be within +-{entry_x_max(g, params):.2f} mm")
    ch = np.array([0.0, g.channel_y, e[2]])
    d_entry = g.channel_diameter if entry_side else g.anchor_diameter
    # the entry hole, from outside the face to the channel: started far enough out that its end disc clears the
    # face even where the hole meets it at a slant (a disc ending inside would leave a flat ceiling)
    u = (ch - e) / np.linalg.norm(ch - e)
    e_out = e - (over + d_entry / max(abs(float(u @ entry_normal(g, entry_side))), 0.2)) * u
    fc_pal, fc_dor, z_feather = feather_cuts(g, th.theta_2t, params.thumb_trim_wall)
    if z_feather >= z_strip0:
        raise InputError("thumb.theta_2t", th.theta_2t, f"metacarpal too flat: its feather edges on the hub plane "
                         f"are cut back to z = {z_feather:.1f} mm, past the flexure strip's start at {z_strip0:.1f} mm")
    # a side entry runs level with the channel between the strip pocket and the palmar face: the channel's bore
    side_p, side_d = side_print_tools(g, root - over, j, screw_z)
    return (cut(meta_pal, *entry_tools(d_entry / 2, e_out, ch), *fc_pal, *side_p),
            cut(meta_dor, *fc_dor, *side_d))


def entry_tools(r, a, b):
    """The cable's entry bore from a (outside the face) to b (the channel), for a link printed on its side
    (+x up): a bore steeper than :data:`ENTRY_STEEP_DEG` is round and, rising, ends in a cone of
    :data:`ENTRY_TIP_DEG` half-angle (a flat end there would be a ceiling); a flatter one is a teardrop."""
    import cadquery as cq
    a, b = np.asarray(a, float), np.asarray(b, float)
    ax = (b - a) / np.linalg.norm(b - a)
    if abs(ax[0]) < math.sin(math.radians(ENTRY_STEEP_DEG)):
        return [teardrop(r, a, b, PRINT_UP_SIDE)]
    if ax[0] <= 0:
        return [cylinder(r, a, b)]
    tip = r / math.tan(math.radians(ENTRY_TIP_DEG))
    return [cylinder(r, a, b).fuse(cq.Solid.makeCone(r, 0.0, tip, cq.Vector(*b), cq.Vector(*ax))).clean()]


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
