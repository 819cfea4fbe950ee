"""Servo reference bodies (catalogue envelope incl. horn) and their mount plates.

Servo frame: origin on the output-shaft axis at the case top face; z along
the shaft (out of the case); x along the long axis, towards the far end of the
case from the shaft; y across. The case is x in [-shaft_offset, L -
shaft_offset], y in [-W/2, W/2], z in [-H, 0]; the flange tabs lie across the
long axis below the top face; the gear boss and the horn disc sit on the shaft.
"""
from __future__ import annotations

import numpy as np

from handcad.parts.geometry import box, cut, cylinder, fuse, transform, world_bounds


def centre_x(s) -> float:
    return s.body_length_mm / 2 - s.shaft_offset_mm


def flange_z(s) -> tuple[float, float]:
    top = -s.flange_top_below_top_mm
    return top - s.flange_thickness_mm, top


def envelope(s):
    """The servo as bought, one solid in the servo frame: case, flange, boss, horn."""
    L, W, H = s.body_length_mm, s.body_width_mm, s.body_height_mm
    xc = centre_x(s)
    f0, f1 = flange_z(s)
    case = box(-s.shaft_offset_mm, L - s.shaft_offset_mm, -W / 2, W / 2, -H, 0.0)
    tabs = box(xc - s.flange_span_mm / 2, xc + s.flange_span_mm / 2, -W / 2, W / 2, f0, f1)
    boss = cylinder(s.boss_radius_mm, (0, 0, -0.5), (0, 0, s.boss_height_mm))
    horn = cylinder(s.horn_radius_mm, (0, 0, s.boss_height_mm), (0, 0, s.horn_top))
    return fuse(case, tabs, boss, horn)


def envelope_bounds(s) -> np.ndarray:
    """(2, 3) min/max corners of the envelope in the servo frame."""
    r = max(s.horn_radius_mm, s.body_width_mm / 2)
    xc = centre_x(s)
    return np.array([[min(-s.shaft_offset_mm, xc - s.flange_span_mm / 2, -r), -r, -s.body_height_mm],
                     [max(s.body_length_mm - s.shaft_offset_mm, xc + s.flange_span_mm / 2, r), r, s.horn_top]])


def plate_bounds(s, params) -> np.ndarray:
    """(2, 3) min/max corners of the mount plate under the flange, servo frame."""
    m = params.mount_plate_margin
    xc = centre_x(s)
    f0, _ = flange_z(s)
    return np.array([[xc - s.flange_span_mm / 2 - m, -s.body_width_mm / 2 - m, f0 - params.mount_plate_thickness],
                     [xc + s.flange_span_mm / 2 + m, s.body_width_mm / 2 + m, f0]])


def keepout_bounds(s, params) -> np.ndarray:
    """Envelope and mount plate together (servo frame), for the layout."""
    e, plate = envelope_bounds(s), plate_bounds(s, params)
    return np.array([np.minimum(e[0], plate[0]), np.maximum(e[1], plate[1])])


def mount_plate_local(s, params):
    """Plate under the flange (servo frame): the case drops through its cut-out, the tabs screw to it."""
    return box(*plate_bounds(s, params).T.ravel())


def cutout_bounds(s, params) -> np.ndarray:
    """(2, 3) the case's cut-out through the plate (servo frame; along z the plate's thickness)."""
    c = params.servo_clearance
    f0, _ = flange_z(s)
    return np.array([[-s.shaft_offset_mm - c, -s.body_width_mm / 2 - c, f0 - params.mount_plate_thickness],
                     [s.body_length_mm - s.shaft_offset_mm + c, s.body_width_mm / 2 + c, f0]])


def mount_tools_local(s, params, tap_d):
    """Cut-out for the case and the tab screw holes (through the plate and a boss under it), servo frame."""
    xc = centre_x(s)
    f0, _ = flange_z(s)
    cb = cutout_bounds(s, params)
    tools = [box(cb[0, 0], cb[1, 0], cb[0, 1], cb[1, 1], -s.body_height_mm - 50.0, f0 + 0.1)]
    deep = params.mount_plate_thickness + params.mount_boss_extra + 1
    for sx in (-1, 1):
        x = xc + sx * s.tab_hole_spacing_mm / 2
        tools.append(cylinder(tap_d / 2, (x, 0, f0 - deep), (x, 0, f0 + 0.1)))
    return tools


def mount_screw_sites(s, params, T, y_wall: float, pilot_d: float) -> list[dict]:
    """Where a mount screws to its wall (world): a boss at the plate's wall end on the face away from the
    flange (where the case is not), each with a screw along y through the wall into it. Returns
    [{"box": (2, 3) the boss, "at": the screw's axis on the wall plane, "axis": from the wall into the boss,
    "up": the mount's print-up}]; none if the plate does not reach the wall along y or its shaft lies along y.

    Where the case's cut-out reaches the boss's depth, the plate's two ends beyond it (its tabs' regions)
    take a boss and a screw each; else one boss across the plate's end takes two screws."""
    a = T[:3, 2]
    ia = int(np.argmax(np.abs(a)))
    P = world_bounds(T, plate_bounds(s, params))
    if ia == 1 or P[0, 1] < y_wall < P[1, 1]:
        return []
    side = 1.0 if y_wall >= P[1, 1] else -1.0        # the wall is on the plate's +y (or -y) side
    ib = 3 - ia - 1
    depth, extra = params.mount_boss_depth, params.mount_boss_extra
    yb = sorted((y_wall, y_wall - side * depth))
    along_a = (P[0, ia] - extra, P[1, ia]) if a[ia] > 0 else (P[0, ia], P[1, ia] + extra)
    C = world_bounds(T, cutout_bounds(s, params))
    need = pilot_d + 2 * params.mount_boss_wall
    if C[1, 1] > yb[0] and C[0, 1] < yb[1]:
        spans = [((P[0, ib], C[0, ib]), (0.5,)), ((C[1, ib], P[1, ib]), (0.5,))]
    else:
        spans = [((P[0, ib], P[1, ib]), (0.25, 0.75))]
    out = []
    for (lo, hi), fracs in spans:
        if (hi - lo) * min(fracs[0], 1 - fracs[-1]) * 2 < need:
            continue
        b = np.zeros((2, 3))
        b[:, ia], b[:, ib], b[:, 1] = along_a, (lo, hi), yb
        for f in fracs:
            at = np.zeros(3)
            at[ia], at[ib], at[1] = 0.5 * sum(along_a), lo + f * (hi - lo), y_wall
            out.append({"box": b, "at": at, "axis": np.array([0.0, -side, 0.0]), "up": -np.sign(a[ia]) * np.eye(3)[ia]})
    return out


def mount_shape(s, params, T, y_wall: float, tap_d: float, sites=(), pilots=()):
    """World mount: the plate under the flange, extended along y to the wall plane y = y_wall (touching it),
    with the bosses of ``sites`` (:func:`mount_screw_sites`) and their screws' pilots ``pilots`` (tools)."""
    plate = transform(mount_plate_local(s, params), T)
    bb = plate.BoundingBox()
    if y_wall > bb.ymax:
        ext = box(bb.xmin, bb.xmax, bb.ymin, y_wall, bb.zmin, bb.zmax)
    elif y_wall < bb.ymin:
        ext = box(bb.xmin, bb.xmax, y_wall, bb.ymax, bb.zmin, bb.zmax)
    else:
        ext = plate
    bosses = {id(st["box"]): st["box"] for st in sites}       # the screws of one boss share its box
    if bosses:
        ext = fuse(ext, *(box(*b.T.ravel()) for b in bosses.values()))
    return cut(ext, *[transform(t, T) for t in mount_tools_local(s, params, tap_d)], *pilots)
