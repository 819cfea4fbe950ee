"""Finger links: per finger 4 PLA shell halves, 1 TPU strip, 1 PET insert.

Everything is modelled in the local finger frame of
:func:`handcad.design.kinematics.finger_base2world` (X flexion axis, Y dorsal, Z
along the straight finger, origin at the base joint) and moved to the world.
The sandwich plane is Y = 0: the palmar half is Y in [-T/2, 0], the dorsal
half [0, T/2]. A joint centre is the middle of the free flexure length ``g``
at the strip plane; link 1 spans z in [g/2, l1 - g/2], link 2 [l1 + g/2,
l1 + l2] (the fingertip is at l1 + l2). The palmar side of every joint is a
wedge opening ``range/2 + margin`` on each side, so a joint flexes through
its range before the palmar faces meet (they meet as a stop). The cable
channel runs palmar of the strip to a knot hole near the tip: at the distal joint
and through link 2 at ``channel_y`` (the closest to the strip its wall allows),
and through link 1 sloping out to ``channel_y_base`` at the base joint (the
farthest the palmar wall allows), so the base joint's moment arm |channel_y_base|
is the larger: one tension turns the base joint more per unit stiffness, and the
base bends first (the paper's Fig. 7e) with margin over the strip's stiffness ratio.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from handcad.core.errors import InputError
from handcad.core.frames import rot_x
from handcad.design import kinematics
from handcad.design.profile import FINGERS
from handcad.design.linkmin import LinkSection, shortest_links, wedge_deg
from handcad.parts.flexure import strip_shape, strip_volume
from handcad.parts.geometry import box, cut, cylinder, on_bed, prism_x, transform
from handcad.parts.part import Part
from handcad.parts.pet import pet_outline, pet_shape

PET_WINDOW_MIN = 0.5       # narrowest relief window in the PET sheet worth cutting (mm, a few laser kerfs)
PET_KEEP_MIN = 0.3         # narrowest PET left across the base joint (a rail or the bridge), mm: it must survive handling
FLEXURE_MIN_THICKNESS_MM = 0.5   # thinnest TPU section (the wall check's flexure_min_wall_mm; a test keeps them equal)

BED_PALMAR = rot_x(-90.0)   # mating face (local y = 0) down
BED_DORSAL = rot_x(90.0)


@dataclass(frozen=True)
class LinkGeom:
    """The cross-section and joint figures of one finger (or the thumb), mm and deg."""
    thickness: float
    width: float
    gap: float
    strip_width: float
    strip_thickness: float
    base_notch_width: float | None   # strip width at the base joint (None: no thinning)
    base_notch_thickness: float | None   # strip thickness at the base joint (None: no thinning)
    pet_thickness: float
    pocket_width: float              # strip/PET pocket in the shells
    channel_diameter: float
    channel_y: float                 # cable channel axis at the distal joint and in link 2 (palmar of the strip: < 0)
    channel_y_base: float            # the farthest out the palmar wall allows: a finger's base joint (link 1 slopes
                                     # between them), the thumb's whole channel (parts/thumb.py)
    screw_x: float                   # clamping screws at x = +-screw_x
    screw_clearance: float
    screw_tap: float
    screw_floor: float               # below a blind tap hole
    anchor_diameter: float           # knot hole at the cable anchor
    wedge_deg: tuple[float, ...]     # palmar wedge half-angle at each flexure joint

    @property
    def half(self) -> float:
        return self.thickness / 2

    def wedge(self, joint: int) -> float:
        """Length along Z of the palmar wedge at a joint, at the outer palmar face."""
        return self.half * math.tan(math.radians(self.wedge_deg[joint]))


def tpu_layer_mm() -> float:
    """The TPU print layer (materials.toml [tpu.print]); the base joint's notch is whole layers from each face, so
    the first layer must be as thick as the others."""
    from handcad.core.catalogue import material
    pr = material("tpu").get("print", {})
    layer = float(pr.get("layer_height_mm", 0.2))
    first = float(pr.get("first_layer_height_mm", layer))
    if abs(first - layer) > 1e-9:
        raise InputError("materials.tpu.print.first_layer_height_mm", first,
                         f"must equal layer_height_mm {layer:g}: the base joint is thinned by whole layers from each face")
    return layer


def link_geom(thickness, width, ranges_hi_deg, params, hw, thinned: bool, field: str) -> LinkGeom:
    """Derive a link cross-section from the part parameters and the hardware; InputError if it cannot fit."""
    scr = hw.finger_screw
    t = hw.tpu_thickness_mm
    screw_x = width / 2 - params.screw_edge_wall - scr.clearance_diameter_mm / 2
    strip_w = 2 * (screw_x - scr.clearance_diameter_mm / 2 - params.screw_edge_wall - params.strip_side_clearance)
    if strip_w < 1.0:
        raise InputError(field, round(float(width), 3), f"link width leaves a {strip_w:.2f} mm strip beside the "
                         f"{scr.key} clamping screws; needs >= 1 mm (widen params.finger_width or space the fingers)")
    ch_d = hw.cable_diameter_mm + params.cable_channel_clearance
    ch_y = -(t / 2 + params.cable_wall + ch_d / 2)
    if -ch_y + ch_d / 2 + params.cable_wall > thickness / 2:
        raise InputError(field, thickness, "too thin for the strip, the cable channel and its walls")
    ch_y_base = -(thickness / 2 - params.cable_wall - ch_d / 2)
    t_base = t - 2 * params.base_joint_layers_off * tpu_layer_mm() if thinned else t
    if t_base < FLEXURE_MIN_THICKNESS_MM - 1e-9:
        raise InputError("params.base_joint_layers_off", params.base_joint_layers_off,
                         f"thins the {t:g} mm strip to {t_base:.2f} mm at the base joint; "
                         f"needs >= {FLEXURE_MIN_THICKNESS_MM} mm of TPU")
    wedges = tuple(wedge_deg(hi, link_section(params)) for hi in ranges_hi_deg)
    if max(wedges) >= 85.0:
        raise InputError("joint_ranges", ranges_hi_deg, "joint range too wide for a wedge gap (< 162 deg)")
    return LinkGeom(thickness=thickness, width=width, gap=params.joint_gap, strip_width=strip_w,
                    strip_thickness=t, base_notch_width=strip_w * params.base_joint_width_ratio if thinned else None,
                    base_notch_thickness=t_base if thinned else None,
                    pet_thickness=hw.pet_thickness_mm, pocket_width=strip_w + 2 * params.strip_side_clearance,
                    channel_diameter=ch_d, channel_y=ch_y, channel_y_base=ch_y_base, screw_x=screw_x,
                    screw_clearance=scr.clearance_diameter_mm, screw_tap=scr.tap_diameter_mm,
                    screw_floor=params.screw_floor, anchor_diameter=params.anchor_diameter,
                    wedge_deg=wedges)


def finger_width(design, params) -> float:
    """The finger width: params.finger_width, narrowed to keep params.finger_side_gap to the nearest finger."""
    bases = kinematics.finger_bases(design)
    nearest = min(np.hypot(*(bases[a] - bases[b])[:2]) for i, a in enumerate(FINGERS) for b in FINGERS[i + 1:])
    w = min(params.finger_width, nearest - params.finger_side_gap)
    if w < params.finger_width_min:
        raise InputError("params.finger_width_min", params.finger_width_min,
                         f"finger bases {nearest:.1f} mm apart leave only {w:.1f} mm per finger")
    return w


def finger_geometries(design, params, hw) -> dict[str, LinkGeom]:
    w = finger_width(design, params)
    jr = design.joint_ranges
    g = link_geom(params.finger_thickness, w, (jr.finger_proximal[1], jr.finger_distal[1]), params, hw,
                  thinned=True, field="params.finger_width")
    for f in FINGERS:
        _check_lengths(design.fingers[f], jr, f, params)
    return {f: g for f in FINGERS}


def link_section(params) -> LinkSection:
    """The figures of the printed finger that bound its link lengths (design/linkmin.py's rule)."""
    return LinkSection(thickness=params.finger_thickness, joint_gap=params.joint_gap,
                       stop_margin_deg=params.joint_stop_margin_deg, anchor_diameter=params.anchor_diameter,
                       anchor_from_tip=params.anchor_from_tip)


def _check_lengths(links, ranges, finger: str, params) -> None:
    """Each link must keep its full thickness at mid-link, past both wedges and the tip anchor (the optimizer
    bounds its search by the same rule, so only a hand-written design meets this refusal)."""
    need1, need2 = shortest_links(ranges.finger_proximal[1], ranges.finger_distal[1], link_section(params))
    if links.l1 <= need1:
        raise InputError(f"fingers.{finger}.l1", links.l1, f"must exceed {need1:.2f} mm (joint wedges at mid-link)")
    if links.l2 <= need2:
        raise InputError(f"fingers.{finger}.l2", links.l2, f"must exceed {need2:.2f} mm (joint wedge, tip anchor)")


# --- one link's shell halves (local frame) -----------------------------------

def shell_halves(g: LinkGeom, a: float, b: float, wedge_a: int | None, wedge_b: int | None,
                 channel_end: float | None, anchor_z: float | None, screw_z: float, base_link: bool = False,
                 channel_up=None, channel_start: float | None = None):
    """(palmar, dorsal) halves of a straight link between joint centres a < b.

    ``wedge_a`` / ``wedge_b``: joint index of a flexure at that end (None: the end
    is flush at a / b: a fingertip). ``channel_end``: where the cable channel stops
    (None: through); ``anchor_z``: a knot hole from the palmar face to the channel.
    ``base_link``: link 1, whose channel slopes from ``channel_y_base`` at a to ``channel_y`` at b.
    ``channel_up``: the print-up direction of a half printed on its side (the thumb's): the channel a teardrop.
    ``channel_start``: where the channel starts (None: through the end at a; the thumb's starts at its root's bend).
    """
    h = g.half
    za = a + g.gap / 2 if wedge_a is not None else a
    zb = b - g.gap / 2 if wedge_b is not None else b
    pa = za + (g.wedge(wedge_a) if wedge_a is not None else 0.0)
    pb = zb - (g.wedge(wedge_b) if wedge_b is not None else 0.0)
    w2 = g.width / 2
    palmar = prism_x([(0.0, za), (0.0, zb), (-h, pb), (-h, pa)], -w2, w2)
    dorsal = box(-w2, w2, 0.0, h, za, zb)
    p2 = g.pocket_width / 2
    over = 1.0  # tools reach past the faces they open
    z_end = channel_end if channel_end is not None else zb + over
    y_a = g.channel_y_base if base_link else g.channel_y
    slope = (g.channel_y - y_a) / (zb - za)
    z0 = za - over if channel_start is None else channel_start
    c0, c1 = (0, y_a + slope * (z0 - za), z0), (0, y_a + slope * (z_end - za), z_end)
    if channel_up is None:
        channel = cylinder(g.channel_diameter / 2, c0, c1)
    else:
        from handcad.parts.digits.shapes import teardrop
        channel = teardrop(g.channel_diameter / 2, c0, c1, channel_up)
    tools_p = [box(-p2, p2, -g.strip_thickness / 2, over, za - over, zb + over), channel]
    if anchor_z is not None:
        tools_p.append(cylinder(g.anchor_diameter / 2, (0, -h - over, anchor_z),
                                (0, g.channel_y, anchor_z)))   # into the channel, short of the strip pocket
    tools_d = [box(-p2, p2, -over, g.strip_thickness / 2 + g.pet_thickness, za - over, zb + over)]
    for sx in (-g.screw_x, g.screw_x):
        tools_p.append(cylinder(g.screw_tap / 2, (sx, -h + g.screw_floor, screw_z), (sx, over, screw_z)))
        tools_d.append(cylinder(g.screw_clearance / 2, (sx, -over, screw_z), (sx, h + over, screw_z)))
    return cut(palmar, *tools_p), cut(dorsal, *tools_d)


def pet_relief(g: LinkGeom, params, materials=None):
    """The PET sheet's relief across the base joint's free length: (z_lo, z_hi, kind, keep) or None (parts/pet.py).

    The PET kept across the joint (``keep`` mm of width) is at most ``2 * params.pet_relief_rail`` and at most
    what keeps the joint-stiffness model's K_base / K_distal (:func:`handcad.design.flexure.layer_stiffness`,
    TPU and PET moduli from templates/materials.toml) at ``params.base_stiffness_ratio_target``: on a narrow
    strip (small hands, whose screws take most of the width) two 0.8 mm rails are most of the sheet, and the
    PET alone would make the base joint as stiff as 0.72 x the distal one. The kept width is two rails
    around a window when the window is at least ``PET_WINDOW_MIN`` wide, else one central bridge. Where even
    ``PET_KEEP_MIN`` is more than the target allows (the narrowest strips), that much is kept and the ratio
    ends a little above the target.
    """
    from handcad.design.flexure import layer_stiffness
    from handcad.parts.digits.catalogue import flexure_materials

    m = flexure_materials() if materials is None else materials
    w, gap = g.strip_width, g.gap
    tpu = lambda width: layer_stiffness(m.tpu_modulus, width, g.strip_thickness, gap)
    pet_per_mm = float(layer_stiffness(m.pet_modulus, 1.0, g.pet_thickness, gap))
    base_w = g.base_notch_width if g.base_notch_width is not None else w
    base_t = g.base_notch_thickness if g.base_notch_thickness is not None else g.strip_thickness
    k_distal = float(tpu(w)) + pet_per_mm * w
    k_base_tpu = float(layer_stiffness(m.tpu_modulus, base_w, base_t, gap))
    keep = min(w, 2 * params.pet_relief_rail, (params.base_stiffness_ratio_target * k_distal - k_base_tpu) / pet_per_mm)
    if keep >= w:
        return None
    keep = min(keep, w - PET_WINDOW_MIN)       # a relief is cut at least a few kerfs wide (more relief, softer)
    if keep < PET_KEEP_MIN:                    # the narrowest strips: the least PET that survives handling, and
        keep = PET_KEEP_MIN                    # the ratio a little above the target (the check reports it)
    if w - keep < PET_WINDOW_MIN:
        raise InputError("params.base_stiffness_ratio_target", params.base_stiffness_ratio_target,
                         f"a {w:.2f} mm strip leaves no window of {PET_WINDOW_MIN} mm beside {PET_KEEP_MIN} mm of PET "
                         "across the base joint")
    kind = "rails" if keep / 2 >= PET_KEEP_MIN else "bridge"      # the window is >= PET_WINDOW_MIN (above)
    return (-gap / 2, gap / 2, kind, keep)


def build_finger(design, finger: str, g: LinkGeom, params, hw) -> list[Part]:
    l1, l2 = design.fingers[finger].l1, design.fingers[finger].l2
    L = l1 + l2
    T = kinematics.finger_base2world(design, finger)
    inv = np.linalg.inv(T)
    anchor_z = L - params.anchor_from_tip
    links = {
        "link1": shell_halves(g, 0.0, l1, 0, 1, None, None, l1 / 2, base_link=True),
        "link2": shell_halves(g, l1, L, 1, None, anchor_z, anchor_z, l1 + l2 / 2),
    }
    parts = []
    meta_common = {"finger": finger, "l1_mm": l1, "l2_mm": l2, "thickness_mm": g.thickness, "width_mm": g.width,
                   "joint_gap_mm": g.gap, "channel_diameter_mm": g.channel_diameter,
                   "cable_moment_arm_mm": -g.channel_y, "base_moment_arm_mm": -g.channel_y_base,
                   "wedge_half_angle_deg": list(g.wedge_deg)}
    for link, (palmar, dorsal) in links.items():
        body = f"{finger}_{link}"
        for side, shape, bed in (("palmar", palmar, BED_PALMAR), ("dorsal", dorsal, BED_DORSAL)):
            w = transform(shape, T)
            fast = {hw.finger_screw.key: 2} if side == "palmar" else {}   # the palmar half is tapped
            parts.append(Part(f"{finger}_{link}_{side}", "finger_shell", "pla", 1, w, body,
                              on_bed(w, inv, bed), dict(meta_common, link=link, side=side,
                                                        screw=hw.finger_screw.key, fasteners=fast)))
    z0, z1 = -params.strip_mount_length, L - params.tip_wall
    strip = strip_shape(g.strip_width, g.strip_thickness, z0, z1, 0.0, g.gap, g.base_notch_width,
                        g.base_notch_thickness)
    vol = strip_volume(g.strip_width, g.strip_thickness, z1 - z0, g.gap, g.base_notch_width, g.base_notch_thickness)
    w = transform(strip, T)
    parts.append(Part(f"{finger}_flexure", "flexure", "tpu", 1, w, f"{finger}_link1", on_bed(w, inv, BED_DORSAL),
                      dict(meta_common, strip_width_mm=g.strip_width, strip_thickness_mm=g.strip_thickness,
                           strip_length_mm=z1 - z0, base_joint_width_mm=g.base_notch_width,
                           base_joint_thickness_mm=g.base_notch_thickness,
                           base_section_mm2=g.base_notch_width * g.base_notch_thickness,
                           distal_section_mm2=g.strip_width * g.strip_thickness,
                           section_ratio=params.base_joint_width_ratio * g.base_notch_thickness / g.strip_thickness,
                           volume_mm3=vol,
                           joints_z_mm=[0.0, l1], deformable="shown straight, moves with link1", fasteners={})))
    y0 = g.strip_thickness / 2
    relief = pet_relief(g, params)
    pet = transform(pet_shape(g.strip_width, g.pet_thickness, y0, z0, z1, relief), T)
    parts.append(Part(f"{finger}_pet", "pet_insert", "pet", 1, pet, f"{finger}_link1", on_bed(pet, inv, BED_DORSAL),
                      dict(meta_common, sheet_thickness_mm=g.pet_thickness, deformable="moves with link1", fasteners={},
                           base_relief_z_mm=None if relief is None else [relief[0], relief[1]],
                           base_relief_kind=None if relief is None else relief[2],
                           base_joint_width_mm=g.strip_width if relief is None else relief[3]),
                      outline=pet_outline(g.strip_width, z0, z1, relief)))
    return parts
