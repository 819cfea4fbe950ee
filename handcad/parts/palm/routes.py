"""The cables' routes through the palm (the rules are :mod:`handcad.parts.routing`).

"palm" layout: each finger cable rises from its pulley straight up into its finger column; the thumb
cable runs straight from its pulley down to the mouth of the metacarpal's chimney on the abduction axis
(handcad.parts.thumb.Root). "wrist_bay" layout: every cable rises from its pulley through a floor hole in
its groove plane (placed by :func:`handcad.parts.palm.layout.plan_bay` with :func:`bay_router`), on through
a guide tube where the straight run to its target would meet the abduction housing, the hub or a servo;
the thumb's tube rises above the chimney's top, so that its run comes down onto the mouth. The thumb
cable's run keeps clear of the thumb at every abduction and flexion (:func:`handcad.parts.clearance.thumb_run_clear`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from handcad.core.mesh import segment_manifold
from handcad.core.errors import InputError
from handcad.core.partset import ENTRY_MIN_ANGLE_DEG
from handcad.parts import clearance as cl
from handcad.parts import routing as rt
from handcad.parts.digits.shapes import radiused_mouth
from handcad.parts.digits.thumbplan import mouth_guide
from handcad.parts.geometry import cylinder
from handcad.parts.palm.layout import meets

FINGER_OF = {"index": "index", "middle": "middle", "ring_pinky": "ring"}     # cable servo -> the finger it closes


@dataclass
class Routes:
    """The routed cables: what they cut into palm_lower and print on its floor, and their records (meta)."""
    tools: list = field(default_factory=list)          # bores and channels cut into palm_lower
    tubes: list = field(default_factory=list)          # guide tubes printed on its floor
    tube_bores: list = field(default_factory=list)     # the bores drilled again through the tubes
    cable_holes: list = field(default_factory=list)    # floor holes (meta)
    routes: list = field(default_factory=list)         # one record per cable (meta)


def route_record(servo, p, pts, params, r_cab, bore_r: float, guides=None) -> dict:
    """A cable route record: its points, the radius of the bores it runs through (its turns sit on their
    edges), the fleet angle of its run off the pulley (and the limit) and, per point, its guide (None: a
    straight run or a sharp edge; else the assembly record's guide: the radiused wall the cable turns over)."""
    return {"servo": servo, "points": [[float(v) for v in q] for q in pts], "bore_radius_mm": float(bore_r),
            "fleet_angle_deg": rt.fleet_angle_deg(p, pts[0], pts[1]),
            "fleet_limit_deg": rt.fleet_limit_deg(p.radius, params, r_cab) - params.fleet_margin_deg,
            "guides": list(guides) if guides is not None else [None] * len(pts)}


def cable_manifold(a, b, r):
    """The cable (radius r) along the run a -> b, its ends trimmed by r: they sit in their guides."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    u = (b - a) / np.linalg.norm(b - a)
    return segment_manifold(a + r * u, b - r * u, r, 16)


AXIS_STEP_MM = 0.5        # spacing of the points on a cable's axis tested against the thumb's region


def cable_axis_points(a, b, r):
    """Points along the axis of :func:`cable_manifold` (a, b, r), ``AXIS_STEP_MM`` apart, both ends included."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    u = (b - a) / np.linalg.norm(b - a)
    p, q = a + r * u, b - r * u
    n = max(2, int(np.ceil(np.linalg.norm(q - p) / AXIS_STEP_MM)) + 1)
    return p + np.linspace(0.0, 1.0, n)[:, None] * (q - p)


UP = np.array([0.0, 0.0, 1.0])      # outward normal of the chimney's top face, where the thumb cable enters
GUIDE_FLARE_MARGIN_DEG = 10.0       # the front-wall hole's mouth opens this much more than the cable turns there


def thumb_run_ok(pp, a) -> bool:
    """The thumb cable's straight run from the palm-fixed point a onto the mouth: steep enough onto the
    chimney's top (ENTRY_MIN_ANGLE_DEG) and clear of the moving thumb."""
    return (rt.face_angle_deg(a, pp.entry0, UP) >= ENTRY_MIN_ANGLE_DEG
            and cl.thumb_run_clear(pp.design, pp.tg, pp.root, a, pp.entry0, pp.r_cab + pp.params.part_clearance))


def tube_box(pp, x, y, z):
    """The box round a guide tube at (x, y) from the floor up to its mouth at z."""
    return np.array([[x - pp.r_tube, y - pp.r_tube, pp.z_floor], [x + pp.r_tube, y + pp.r_tube, z]])


def bay_router(pp, place):
    """route(servo, x, y, placed) -> guide-tube mouth z (z_floor: no tube) for a floor hole at (x, y), or
    None; ``placed``: {servo: ((x, y), mouth z)} of the holes placed before it, whose tubes its run must
    pass and whose runs its tube must not block."""
    boxes = [q.bounds(pp.params) for q in place.values()] + [pp.abd_b, pp.ab]
    return partial(mouth_z, pp, boxes)


@dataclass(frozen=True)
class _Rise:
    """One cable's guide-tube search: its hole (x, y), where it is headed and what its runs must pass."""
    x: float
    y: float
    thumb: bool
    target: np.ndarray
    blocks: list        # boxes its run passes: servos, the abduction housing, the tubes placed before
    runs: list          # the runs placed before: its tube must not block them
    discs: list         # vertical discs its run keeps out of


def mouth_z(pp, boxes, n, x, y, placed):
    """The lowest guide-tube mouth from which the cable of servo n, rising through a floor hole at (x, y),
    runs clear to its target (see :func:`bay_router`); None if there is none."""
    thumb = n == "thumb_flexion"
    others = [tube_box(pp, *xy, z) for xy, z in placed.values() if z > pp.z_floor]
    runs = [(np.array([*xy, z]), pp.targets[m]) for m, (xy, z) in placed.items()]
    # the finger cables keep out of the palm's notch round the hub, the thumb's own cable only out of
    # the hub (it comes down onto the chimney's mouth above it)
    nb = pp.notch_b
    discs = [(0.0, 0.0, pp.hub_r, -pp.params.thumb_hub_height, 0.0) if thumb else (0.0, 0.0, pp.r_notch, nb[0, 2], nb[1, 2])]
    target = pp.targets[n]
    rise = _Rise(x, y, thumb, target, boxes + others, runs, discs)
    # a finger cable's tube ends below its column; the thumb's rises above the mouth, up to under the lid
    top = pp.z_split - pp.r_tube - pp.params.part_clearance if thumb else target[2] - pp.grow
    return rt.rise(pp.z_floor, top, partial(_mouth_clear, pp, rise))


def _mouth_clear(pp, r: _Rise, z):
    """True: this mouth height works; False: it does not; STOP: no higher one can (the tube would meet the
    thumb's swept region or block a run placed before)."""
    x, y = r.x, r.y
    if r.thumb and rt.face_angle_deg((x, y, z), r.target, UP) < ENTRY_MIN_ANGLE_DEG:
        return False
    if rt.seg_hits((x, y, z), r.target, r.blocks, pp.grow, r.discs):
        return False
    if z > pp.z_floor:
        tb = tube_box(pp, x, y, z)
        if any(rt.seg_hits(a, b, [tb], pp.grow) for a, b in r.runs) or meets(tb, [pp.thumb_m], 0.0):
            return rt.STOP
    if r.thumb:
        return cl.thumb_run_clear(pp.design, pp.tg, pp.root, (x, y, z), r.target, pp.r_cab + pp.params.part_clearance)
    # a point of the cable's axis surely inside the thumb's region: it meets it (spares the boolean)
    if cl.inside_thumb(pp.bands, cable_axis_points((x, y, z), r.target, pp.r_cab)).any():
        return False
    return (cable_manifold((x, y, z), r.target, pp.r_cab) ^ pp.thumb_m).is_empty()


def palm_guide(pp, tp) -> tuple[np.ndarray, np.ndarray]:
    """The "palm" layout's guide for the thumb cable: where its run, in the pulley's groove plane towards the
    mouth's point in that plane, leaves the palm's front wall (the footprint's front face; the thumb base stands
    in front of it). The cable runs off the pulley in its groove plane (no fleet angle) through a hole in the
    front wall and turns at the hole's mouth towards the chimney's mouth on the axis. Returns (the cable's
    tangent start on the pulley, the guide)."""
    Eg = np.array([rt.groove_plane_x(tp, pp.params), pp.entry0[1], pp.entry0[2]])
    S = max(rt.tangent_starts(tp, Eg, pp.params, pp.r_cab), key=lambda q: q[2])
    y_face = float(pp.foot[0, 1])
    if not Eg[1] < y_face < S[1]:
        raise InputError("thumb.theta_2t", pp.design.thumb.theta_2t, "the thumb cable's pulley and the chimney's "
                         "mouth are not on either side of the palm's front wall: no place for its guide")
    G = S + (y_face - S[1]) / (Eg[1] - S[1]) * (Eg - S)
    if cl.inside_thumb(pp.bands, G[None, :]).any():
        raise InputError("thumb.theta_2t", pp.design.thumb.theta_2t, "the thumb cable's guide hole in the palm's "
                         "front wall falls in the thumb's pocket")
    return S, G


def palm_routes(pp) -> Routes:
    """The "palm" layout's routes: the thumb cable from its pulley in the groove plane to its guide in the
    pocket's wall (:func:`palm_guide`), then down onto the chimney's mouth on the abduction axis; each finger
    cable straight up from its pulley's groove into its lid channel and column."""
    params, tg, r_cab = pp.params, pp.tg, pp.r_cab
    out = Routes()
    tp = pp.place["thumb_flexion"]
    entry = pp.entry0
    S, G = palm_guide(pp, tp)
    if not thumb_run_ok(pp, G):
        raise InputError("thumb.theta_2t", pp.design.thumb.theta_2t,
                         "the thumb cable's run from its guide in the palm to the chimney's mouth meets the moving thumb "
                         f"or comes onto the mouth flatter than {ENTRY_MIN_ANGLE_DEG:g} deg")
    # the hole's mouth on the front face is radiused (params.cable_bend_d cable diameters), opening a little
    # more than the cable turns there
    u, v = (G - S) / np.linalg.norm(G - S), (entry - G) / np.linalg.norm(entry - G)
    flare = math.degrees(math.acos(float(np.clip(u @ v, -1.0, 1.0)))) + GUIDE_FLARE_MARGIN_DEG
    R, r0 = params.cable_bend_d * pp.hw.cable_diameter_mm, tg.channel_diameter / 2
    out.tools += [cylinder(r0, S, G), cylinder(r0, G, entry), radiused_mouth(G, -u, r0, R, flare, UP)]
    bore = r0 + R * (1.0 - math.cos(math.radians(flare)))
    K, guide = mouth_guide(S, G, entry, r0, R, flare, r_cab, "palm_lower")
    out.routes.append(dict(route_record("thumb_flexion", tp, [S, K, entry], params, r_cab, bore, [None, guide, None]),
                           entry_face_angle_deg=rt.face_angle_deg(G, entry, UP)))
    for n, f in FINGER_OF.items():
        xy, p = pp.lines[f], pp.place[n]
        k = (p.radius + r_cab) / p.radius      # the cable's axis on the groove
        pt = min((p.groove_point(params, (0.0, sg * k)) for sg in (-1.0, 1.0)), key=lambda q: np.linalg.norm(q[:2] - xy))
        out.routes.append(route_record(n, p, [pt, np.array([xy[0], xy[1], pp.z_split]),
                                              pp.digits.entry_point(f, xy)], params, r_cab,
                                       pp.geoms[f].channel_diameter / 2))
    return out


def bay_routes(pp) -> Routes:
    """The "wrist_bay" layout's routes: every cable rises from its pulley, in the groove plane, through its
    hole in the palm floor (pp.bay_holes); where the straight run on to its target would meet the abduction
    housing, the hub or a servo, a guide tube printed on the floor carries it up to where that run is clear."""
    params, tg, r_cab, z_bot, z_floor = pp.params, pp.tg, pp.r_cab, pp.z_bot, pp.z_floor
    out = Routes()
    for n, p in pp.place.items():
        (x, y), z_mouth = pp.bay_holes[n]
        f = FINGER_OF.get(n)
        target = pp.targets[n]
        if f is None:
            entry = target
        hb, top = np.array([x, y, z_bot]), np.array([x, y, z_floor])
        S = max(rt.tangent_starts(p, hb, params, r_cab), key=lambda q: q[2])
        pts = [S, hb, top]
        if z_mouth > z_floor:
            mouth = np.array([x, y, z_mouth])
            out.tubes.append(cylinder(pp.r_tube, (x, y, z_floor - params.palm_floor / 2), mouth))
            pts.append(mouth)
        pts.append(target)
        bore = [cylinder(pp.r_hole, (x, y, z_bot - 1), (x, y, max(z_mouth, z_floor) + 1))]
        if f is not None:
            pts.append(pp.digits.entry_point(f, pp.lines[f]))
        else:
            bore.append(cylinder(tg.channel_diameter / 2, pts[-2], entry))
        out.tools += bore
        out.tube_bores += bore
        out.cable_holes.append({"servo": n, "xy": [float(x), float(y)], "radius_mm": pp.r_hole,
                                "z_mm": [float(z_bot), float(z_floor)],
                                "guide_tube_top_mm": float(z_mouth) if z_mouth > z_floor else None,
                                "guide_tube_radius_mm": pp.r_tube})
        rec = route_record(n, p, pts, params, r_cab, pp.r_hole)
        if f is None:
            rec["entry_face_angle_deg"] = rt.face_angle_deg(pts[-2], entry, UP)
        out.routes.append(rec)
    return out
