"""Where the servos go: four cable servos in two rows inside the palm ("palm" layout) or in a 2 x 2 grid
in a wrist bay below it ("wrist_bay"), with the floor holes their cables rise through; the pulleys'
radii from the tendon excursions."""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from handcad.core.errors import InputError
from handcad.core.frames import frame
from handcad.design import kinematics
from handcad.design.profile import FINGERS
from handcad.parts import pulley as pl
from handcad.parts import routing as rt
from handcad.parts import servo as sv
from handcad.parts.geometry import world_bounds


@dataclass
class Placement:
    name: str
    spec: object
    T: np.ndarray              # servo frame -> world
    radius: float | None = None
    meta: dict | None = None

    def bounds(self, params, with_pulley=True) -> np.ndarray:
        lb = sv.keepout_bounds(self.spec, params)
        if with_pulley and self.radius is not None:
            R = self.radius + params.pulley_flange
            lb = np.array([np.minimum(lb[0], [-R, -R, 0]), np.maximum(lb[1], [R, R, self.spec.horn_top + pl.pulley_height(params)])])
        return world_bounds(self.T, lb)

    def groove_point(self, params, local_dir) -> np.ndarray:
        """World point on the groove at radius, in the servo-frame direction local_dir (x, y)."""
        d = np.array([local_dir[0], local_dir[1], 0.0]) * self.radius
        p = np.array([d[0], d[1], pl.groove_z(self.spec, params), 1.0])
        return (self.T @ p)[:3]


def boxes_overlap(a, b, gap) -> bool:
    return bool(np.all(a[0] - gap < b[1]) and np.all(b[0] - gap < a[1]))


def vertical_servo(spec, direction: int, groove_x: float, shaft_y: float, shaft_z: float, params) -> np.ndarray:
    """Servo frame with the long axis pointing down (-z) and the shaft along direction*x."""
    X, Z = np.array([0.0, 0.0, -1.0]), np.array([float(direction), 0.0, 0.0])
    origin = np.array([groove_x - direction * pl.groove_z(spec, params), shaft_y, shaft_z])
    return frame(X, np.cross(Z, X), Z, origin)


def cable_lines(design, geoms) -> dict[str, np.ndarray]:
    """World (x, y) of each finger's vertical cable line (its channel at the base joint, open pose)."""
    out = {}
    for f in FINGERS:
        T = kinematics.finger_base2world(design, f)
        out[f] = (T @ np.array([0.0, geoms[f].channel_y_base, 0.0, 1.0]))[:2]
    return out


def excursions(design, arms: dict, thumb_arm: float) -> dict[str, tuple[float, float]]:
    """(base joint's moment arm, excursion) mm per cable servo: sum of arm x joint travel over the cable's
    flexures; ``arms`` {finger: (base joint's arm, distal joint's arm)}, ``thumb_arm`` the thumb flexion's.
    Ring and pinky share a servo: the larger excursion."""
    jr = design.joint_ranges
    fin = lambda f: (arms[f][0] * math.radians(jr.finger_proximal[1] - jr.finger_proximal[0])
                     + arms[f][1] * math.radians(jr.finger_distal[1] - jr.finger_distal[0]))
    out = {f: (arms[f][0], fin(f)) for f in ("index", "middle")}
    out["ring_pinky"] = (arms["ring"][0], max(fin("ring"), fin("pinky")))
    out["thumb_flexion"] = (thumb_arm, thumb_arm * math.radians(jr.thumb_flexion[1] - jr.thumb_flexion[0]))
    return out


def _extent(spec, params, radius):
    """(above, below) the shaft of a vertical servo incl. pulley: world z reach."""
    lb = sv.keepout_bounds(spec, params)
    R = radius + params.pulley_flange
    return max(-lb[0, 0], R), lb[1, 0]


def layout_palm(lines, radii, hw, params, z_top, keepouts, sweeps=(), offsets=(0.0,)):
    """Two rows inside the palm; None if it does not fit under z_top or collides.

    ``keepouts``: world AABBs to stay ``part_clearance`` clear of; ``sweeps``:
    manifolds (the fingers' grown swept regions) no servo box may meet; ``offsets``: how far (mm, nearest
    first) a pulley's groove may sit off its cable line (the cable then runs up to the line slanted, in the
    groove plane).
    """
    s, c = hw.cable_servo, params.part_clearance
    up, down = _extent(s, params, max(radii.values()))
    z1 = z_top - c - up
    z2 = z1 - (up + down + c)
    ptw = pl.pulley_height(params)
    xm = lines["middle"][0]
    plan = {"index": (+1, lines["index"], z1), "ring_pinky": (-1, lines["ring"], z1),
            "middle": (+1, lines["middle"], z2),
            "thumb_flexion": (-1, np.array([xm + ptw + c + 2 * params.pulley_flange, lines["middle"][1]]), z2)}
    out = {}
    for n, (d, xy, z) in plan.items():
        for off, side in [(o, sd) for o in offsets for sd in (-1.0, 1.0)]:   # the shaft palmar of the line first
            out[n] = Placement(n, s, vertical_servo(s, d, xy[0], xy[1] + side * (radii[n] + off), z, params), radii[n])
            b = out[n].bounds(params)
            if not any(boxes_overlap(b, k, c) for k in keepouts) and not meets(b, sweeps, c):
                break
    return out if _fits(out, lines, params, z_top, keepouts, sweeps) else None


def meets(bounds, sweeps, grow) -> bool:
    """Does the AABB (grown by ``grow``) meet any of the manifolds?"""
    if not sweeps:
        return False
    import manifold3d
    lo, hi = bounds[0] - grow, bounds[1] + grow
    boxm = manifold3d.Manifold.cube(tuple(float(v) for v in hi - lo)).translate(tuple(float(v) for v in lo))
    return any((boxm ^ s).volume() > 0.0 for s in sweeps)


def layout_bay(radii, hw, params, centre_x, y_front, z_top):
    """2 x 2 grid in a wrist bay below the palm, pulleys towards the middle, shafts along x."""
    s, c = hw.cable_servo, params.part_clearance
    up, _ = _extent(s, params, max(radii.values()))
    R = max(max(radii.values()) + params.pulley_flange, s.horn_radius_mm, s.body_width_mm / 2)
    pitch = 2 * R + c
    zs = z_top - c - up
    gx = pl.pulley_height(params) / 2 + c / 2
    plan = {"index": (-1, +1, 0), "middle": (+1, -1, 0), "ring_pinky": (+1, -1, 1), "thumb_flexion": (-1, +1, 1)}
    out = {}
    for n, (d, side, row) in plan.items():
        ysh = y_front + c + R + row * pitch
        out[n] = Placement(n, s, vertical_servo(s, d, centre_x + side * gx, ysh, zs, params), radii[n], {"row": row})
    return out


def _fits(pl_, lines, params, z_top, keepouts, sweeps=()) -> bool:
    c = params.part_clearance
    bounds = {n: p.bounds(params) for n, p in pl_.items()}
    if any(boxes_overlap(bounds[a], bounds[b], c) for a, b in combinations(bounds, 2)):
        return False
    if any(boxes_overlap(b, k, c) for b in bounds.values() for k in keepouts):
        return False
    if any(meets(b, sweeps, 0.0) for b in bounds.values()):
        return False
    # vertical cable lines from each finger pulley up to the lid must pass clear of the other servos
    for n, f in (("index", "index"), ("middle", "middle"), ("ring_pinky", "ring")):
        x, y = lines[f]
        seg = np.array([[x, y, pl_[n].T[2, 3]], [x, y, z_top]])
        if any(boxes_overlap(seg, bounds[m], c) for m in bounds if m != n):
            return False
    return True


def bay_box(place, params, z_bot) -> np.ndarray:
    """The wrist bay's outer box around the servo placements, its top at the palm's bottom z_bot."""
    c, w = params.part_clearance, params.palm_wall
    sb = [p.bounds(params) for p in place.values()]
    b = np.array([np.min([q[0] for q in sb], 0) - c - w, np.max([q[1] for q in sb], 0) + c + w])
    b[0, 2] -= params.palm_floor - w
    b[1, 2] = z_bot
    return b


BAY_ROUTE_TRIES = 16       # wrist-bay shifts whose holes fit on which the cable routes are searched


def plan_bay(radii, hw, params, foot, z_bot, ab, r_notch, r_hole, r_tube, router):
    """(placements, bay box, {servo: (floor-hole (x, y), guide-tube mouth z)}, sideways shift) of the
    wrist-bay layout; ``router(placements)`` gives route(servo, x, y, placed) -> mouth z or None.

    Each hole lies in its pulley's groove plane (a line x = const of the floor), inside the palm and the bay
    cavities, clear of the abduction housing by the printable wall and of the thumb hub's keep-out by a
    guide tube and the part clearance, and where its cable's route on is clear (the router); holes on one
        line keep the printable wall between their bores (tubes may merge). The bay starts under the palm's centre and
    shifts sideways (``params.bay_shift_step``) until every hole finds its place."""
    c, w = params.part_clearance, params.palm_wall
    skin = params.pocket_skin + params.pocket_skin_margin
    m1, d_sep = r_hole + skin, 2 * r_hole + skin       # bores on one line keep the printable wall between them
    r_keep = r_notch + r_tube + c
    palm_cav = np.array([foot[0] + w, foot[1] - w])
    c0, half = 0.5 * (foot[0, 0] + foot[1, 0]), 0.5 * (foot[1, 0] - foot[0, 0])
    tries = 0
    for k in range(int(half / params.bay_shift_step) + 1):
        for sg in ((0.0,) if k == 0 else (-1.0, 1.0)):
            shift = sg * k * params.bay_shift_step
            place = layout_bay(radii, hw, params, c0 + shift, foot[0, 1], z_bot - c)
            bay_b = bay_box(place, params, z_bot)
            bay_cav = bay_b[:, :2] + np.array([[w, w], [-w, -w]])
            lo, hi = np.maximum(palm_cav[0], bay_cav[0]) + m1, np.minimum(palm_cav[1], bay_cav[1]) - m1
            by_line: dict[float, list] = {}
            for n, p in place.items():
                by_line.setdefault(round(rt.groove_plane_x(p, params), 9), []).append((n, float(p.T[1, 3])))
            if any(not lo[0] <= x <= hi[0] for x in by_line):
                continue
            blocked = {x: [b for b in (rt.rect_block(x, ab[:, :2], m1), rt.disc_block(x, (0.0, 0.0), r_keep)) if b]
                       for x in by_line}
            lines_ = {x: sorted(prefs, key=lambda q: q[1]) for x, prefs in by_line.items()}
            # the holes' places first (cheap), then the routes through them (a few shifts at most)
            if any(rt.line_holes(lines_[x], lo[1], hi[1], blocked[x], d_sep, lambda n, y, placed: 0.0) is None for x in lines_):
                continue
            tries += 1
            if tries > BAY_ROUTE_TRIES:
                break
            holes, route = {}, router(place)
            for x, prefs in lines_.items():
                got = rt.line_holes(prefs, lo[1], hi[1], blocked[x], d_sep, lambda n, y, on_line, x=x: route(
                    n, x, y, {**holes, **{m: ((x, q), z) for m, (q, z) in on_line.items()}}))
                if got is None:
                    break
                holes.update({n: ((x, y), z) for n, (y, z) in got.items()})
            if len(holes) == len(place):
                return place, bay_b, holes, shift
        if tries > BAY_ROUTE_TRIES:
            break
    raise InputError("palm (wrist-bay layout)", "cable holes", "no sideways position of the wrist bay puts every "
                     "cable's floor hole in its pulley's groove plane, clear of the abduction housing and the thumb hub, "
                     "with a clear route on to its finger column or the thumb (tried "
                     f"{min(tries, BAY_ROUTE_TRIES)} positions whose holes fit)")
