"""The palm's printed pieces and what they hold: the servos (bought envelopes), their mounts and pulleys;
``palm_lower`` (the box with the servo cavities, the abduction housing and the cable bores), ``palm_upper``
(the lid with the finger columns) and the ``wrist_bay``; their flange screws."""
from __future__ import annotations

import numpy as np

from handcad.core.errors import InputError
from handcad.parts import pulley as pl
from handcad.parts import servo as sv
from handcad.parts.geometry import box, cut, cylinder, fuse, on_bed, transform
from handcad.parts.palm.layout import meets
from handcad.parts.palm.plan import BIG
from handcad.parts.palm.walls import pocket, skin_cut
from handcad.parts.palm.webs import cut_thin_webs
from handcad.parts.digits.records import count_fasteners
from handcad.parts.part import Part


FLIP_X = np.diag([1.0, -1.0, -1.0, 1.0])       # a mount prints flange face down, its bosses up


def servo_parts(pp) -> tuple[list[Part], dict]:
    """Each servo (the thumb-abduction one too), its mount plate out to its wall, screwed to it through the wall
    (:func:`wall_screws`), and a cable servo's pulley; and {holder: [tools]}: the wall screws' holes."""
    params, hw, w = pp.params, pp.hw, pp.w
    parts, holder_tools = [], {}
    for n, p in dict(pp.place, thumb_abduction=pp.abd).items():
        env = transform(sv.envelope(p.spec), p.T)
        holes = pp.digits.horn_holes(n)              # where the digits screw into the horn (its moulded holes)
        if holes:
            env = cut(env, *holes)
        inv = np.linalg.inv(p.T)
        smeta = {"model": p.spec.name, "datasheet": p.spec.datasheet, "mass_g": p.spec.mass_g,
                 "stall_torque_kgfcm": p.spec.stall_torque_kgfcm, "travel_deg": p.spec.travel_deg,
                 "pulse_us": [p.spec.pulse_min_us, p.spec.pulse_max_us], "layout": pp.layout}
        parts.append(Part(f"servo_{n}", "servo", "bought", 1, env, "palm", on_bed(env, inv, np.eye(4)), smeta))
        in_bay = pp.bay_b is not None and n != "thumb_abduction"
        wall = pp.y_back if n != "thumb_abduction" else max(pp.y_back, pp.ab[1, 1] - w)
        if in_bay:                                  # bay: front row to the front wall, back row to the back
            wall = pp.bay_b[0, 1] + w if p.meta["row"] == 0 else pp.bay_b[1, 1] - w
        holder, name = ("wrist_bay" if in_bay else "palm_lower"), f"servo_mount_{n}"
        sites = sv.mount_screw_sites(p.spec, params, p.T, wall, hw.finger_screw.tap_diameter_mm)
        screws, pilots, tools = wall_screws(pp, holder, name, sites)
        holder_tools.setdefault(holder, []).extend(tools)
        mount = sv.mount_shape(p.spec, params, p.T, wall, hw.finger_screw.tap_diameter_mm, sites, pilots)
        fastenings = [{"id": f"{name}_s{i + 1}", "kind": "screw", "joins": [holder, name], "step": f"servo_{n}",
                       "screw": sc} for i, sc in enumerate(screws)]
        counts, lengths = count_fasteners(fastenings, name, built={name})
        parts.append(Part(name, "servo_mount", "pla", 1, mount, "palm", on_bed(mount, inv, FLIP_X),
                          {"servo": n, "screw": "servo tab screws (bag)", "clearance_mm": params.servo_clearance,
                           "fasteners": {"servo_tab": 2, **counts}, "fastener_lengths": lengths,
                           "holder": holder, "wall_sites_unscrewed": len(sites) - len(screws),
                           "fastenings": fastenings}))
        if p.radius is not None:
            anchor = pl.anchor_local(p.radius, p.spec, params, hw.cable_diameter_mm, hw.finger_screw.head_diameter_mm)
            pul = transform(pl.pulley_local(p.radius, p.spec, params, hw.finger_screw.clearance_diameter_mm, anchor), p.T)
            parts.append(Part(f"pulley_{n}", "pulley", "pla", 1, pul, "palm", on_bed(pul, inv, np.eye(4)),
                              dict(pp.pmeta[n], servo=n, groove_width_mm=params.pulley_groove_width,
                                   fasteners={hw.finger_screw.key: 2, "servo_horn": 1},
                                   anchor=_world_anchor(anchor, p.T))))
    return parts, holder_tools


def holder_boxes(pp, holder: str) -> list[np.ndarray]:
    """The (2, 3) boxes a mount's holder is built from before it is hollowed: palm_lower's box, the abduction
    housing, the rim and the base plate; the wrist bay's box, its flange and its top flange."""
    params, foot, z_bot = pp.params, pp.foot, pp.z_bot
    fl, ft = params.flange_margin, params.flange_thickness
    if holder == "wrist_bay":
        bay_b = pp.bay_b
        top = np.array([np.minimum(bay_b[0, :2], foot[0]) - fl, np.maximum(bay_b[1, :2], foot[1]) + fl])
        return [bay_b.copy(), np.array([[*(bay_b[0, :2] - fl), bay_b[0, 2]], [*(bay_b[1, :2] + fl), bay_b[0, 2] + ft]]),
                np.array([[*top[0], z_bot - params.bay_flange_thickness], [*top[1], z_bot]])]
    ab, z_split = pp.ab, pp.z_split
    return [np.array([[*foot[0], z_bot], [*foot[1], z_split]]), np.array([[*ab[0, :2], z_bot], [*ab[1, :2], ab[1, 2]]]),
            np.array([[*(foot[0] - fl), z_split - params.rim_thickness], [*(foot[1] + fl), z_split]]),
            np.array([[*(foot[0] - fl), z_bot], [*(foot[1] + fl), z_bot + ft]])]


def wall_reach(boxes, at, out_dir) -> float:
    """How far solid material runs from ``at`` along ``out_dir`` (an axis) through the touching ``boxes``."""
    i = int(np.argmax(np.abs(out_dir)))
    sg = float(np.sign(out_dir[i]))
    ivs = [(b[0, i], b[1, i]) for b in boxes if all(b[0, k] <= at[k] <= b[1, k] for k in range(3) if k != i)]
    cur, moved = float(at[i]), True
    while moved:
        moved = False
        for lo, hi in ivs:
            if sg > 0 and lo <= cur + 1e-9 and hi > cur + 1e-9:
                cur, moved = hi, True
            elif sg < 0 and hi >= cur - 1e-9 and lo < cur - 1e-9:
                cur, moved = lo, True
    return abs(cur - float(at[i]))


SPOT_FACE_MM = 0.3         # a wall screw's head relieved into a flange beside it sits on a spot face this deep


def _disc_dirs(ax, n: int = 8) -> list[np.ndarray]:
    """n unit directions across the axis ``ax`` (one of x, y, z), round a disc."""
    i = int(np.argmax(np.abs(ax)))
    u, v = np.eye(3)[(i + 1) % 3], np.eye(3)[(i + 2) % 3]
    return [np.cos(a) * u + np.sin(a) * v for a in 2 * np.pi * np.arange(n) / n]


def wall_screws(pp, holder: str, mount: str, sites) -> tuple[list[dict], list, list]:
    """The screws through the holder's wall into a mount's bosses (``sites``,
    :func:`handcad.parts.servo.mount_screw_sites`): (records in the assembly record's format, the mount's
    pilots, the holder's clearance holes and counterbores). Each screw is driven from outside the hand, its
    head on the wall's outer face (through a rim or flange where the wall has one there; a flange beside the
    axis that the head's disc would meet is relieved round the head and its driver); its length from the
    digits' stack solver, a counterbore only where no series length fits without one; a site where none fits
    gets no screw (the retention check then finds the mount unheld)."""
    from handcad.parts.digits import stack as S
    from handcad.parts.digits.shapes import teardrop
    sc, rules = _screw_rules(pp.hw.finger_screw.key, blind=True)
    boxes = holder_boxes(pp, holder)
    depth = pp.params.mount_boss_depth
    recs, pilots, tools = [], [], []
    for st in sites:
        at, ax = np.asarray(st["at"], float), np.asarray(st["axis"], float)
        t = wall_reach(boxes, at - 1e-6 * ax, -ax)
        if t <= 0:
            continue
        # where the head's disc reaches a flange standing out of the wall beside the axis, the flange is relieved
        # round the head and its driver, from a spot face SPOT_FACE_MM into the wall (no tool face on the wall's)
        r_head = (sc.head_d + pp.params.part_clearance) / 2
        t_head = max(wall_reach(boxes, at - 1e-6 * ax + r_head * d, -ax) for d in _disc_dirs(ax))
        spot = SPOT_FACE_MM if t_head > t + 1e-6 else 0.0
        t_out, t = t, t - spot
        what = f"{mount} wall screw"
        stack = None
        for rmax in (0.0, max(0.0, t - rules.head_wall_min)):
            try:
                stack = S.solve(sc.key, sc.lengths, t, t, t + depth, rules, recess_max=rmax, what=what)
                break
            except InputError:
                continue
        if stack is None:
            continue
        outer = at - t * ax                     # the seat's face: the wall's outer face, or the spot face
        up = (0.0, 0.0, 1.0)
        pilots.append(teardrop(sc.pilot_d / 2, at - ax, outer + stack.pilot_bottom * ax, st["up"]))
        tools.append(teardrop(sc.clear_d / 2, at + ax, outer - ax, up))
        if stack.recess > 0:
            tools.append(teardrop(r_head, outer + stack.recess * ax, outer - ax, up))
        if spot:
            tools.append(teardrop(r_head, outer + stack.recess * ax, outer - (t_head - t_out + spot + 1) * ax, up))
        seat = outer + stack.recess * ax
        recs.append({"key": sc.key, "d_mm": sc.d, "length_mm": stack.length, "head_d_mm": sc.head_d,
                     "head_h_mm": sc.head_h, "seat": [round(float(v), 4) for v in seat],
                     "axis": [float(v) for v in ax], "body": "palm", "clearance": [holder], "into": mount,
                     "rule": "tap", "pilot_d_mm": sc.pilot_d, "clear_d_mm": sc.clear_d,
                     "engagement_min_mm": round(rules.engagement_min, 4),
                     "tip_clearance_min_mm": rules.tip_clearance_min, "floor_min_mm": rules.floor_min,
                     "head_wall_min_mm": rules.head_wall_min, "driver_d_mm": sc.driver_d,
                     "recess_mm": round(stack.recess, 4), "stack": stack.figures(), "standard": sc.standard})
    return recs, pilots, tools


def _world_anchor(anchor, T) -> dict:
    """A pulley's anchor record (:func:`handcad.parts.pulley.anchor_local`) in world coordinates, rounded."""
    w = lambda q: [round(float(v), 4) for v in (T @ np.append(np.asarray(q, float), 1.0))[:3]]
    return {"hole": [w(q) for q in anchor["hole"]], "hole_d_mm": round(anchor["hole_d_mm"], 4),
            "bore": [w(q) for q in anchor["bore"]], "bore_d_mm": round(anchor["bore_d_mm"], 4)}


def cavity_tools(pp) -> tuple[list, int]:
    """The tools that hollow palm_lower: its cavity, the abduction housing's and the servo's clearance (they
    make the walls: the count is returned), then the notch round the hub."""
    params, foot, ab, abd_b, w = pp.params, pp.foot, pp.ab, pp.abd_b, pp.w
    tools = [box(foot[0, 0] + w, foot[1, 0] - w, foot[0, 1] + w, foot[1, 1] - w, pp.z_bot + params.palm_floor, pp.z_split + 1)]
    tools.append(box(ab[0, 0] + w, ab[1, 0] - w, ab[0, 1] + w, ab[1, 1] - w, pp.z_bot + params.palm_floor, ab[1, 2] + 1))
    tools.append(box(*(abd_b + np.array([[-params.servo_clearance] * 3, [params.servo_clearance] * 3])).T.ravel()))
    n_walls = len(tools)
    tools.append(cylinder(pp.r_notch, (0, 0, abd_b[1, 2] - pp.c), (0, 0, pp.z_notch)))
    return tools, n_walls


SKIN_OVERRUN_MM = 1.0      # a wall's skin column reaching the piece's bottom or top face runs on this far past it


def wall_boxes(pp) -> list:
    """The hollow boxes whose walls no pocket may end in (see walls.wall_slabs): the palm box (its bottom and
    top are palm_lower's own faces) and the housing (its bottom is; its top meets the palm box)."""
    foot, ab, z_bot = pp.foot, pp.ab, pp.z_bot
    return [(np.array([[foot[0, 0], foot[0, 1], z_bot], [foot[1, 0], foot[1, 1], pp.z_split]]), pp.w,
             (SKIN_OVERRUN_MM, SKIN_OVERRUN_MM)),
            (np.array([[ab[0, 0], ab[0, 1], z_bot], [ab[1, 0], ab[1, 1], ab[1, 2]]]), pp.w, (SKIN_OVERRUN_MM, 0.0))]


def screw_corners(pp, fp, z0, z1) -> list:
    """Palm-screw positions at the flange corners of footprint fp, where no swept region (a pocket) is."""
    fl = pp.params.flange_margin
    r = pp.hw.palm_screw.head_diameter_mm / 2
    return [(x, y) for x in (fp[0, 0] - fl / 2, fp[1, 0] + fl / 2) for y in (fp[0, 1] - fl / 2, fp[1, 1] + fl / 2)
            if not meets(np.array([[x - r, y - r, z0], [x + r, y + r, z1]]), pp.sweep_m, pp.params.part_clearance)]


def flange_screws(pp) -> tuple[list, list]:
    """(rim, base) screw positions: the lid's into the lower piece's rim, the base plate's (into the wrist
    socket, or through it into the wrist bay's top flange: not where the bay is open below)."""
    params, foot, z_bot, bay_b, w = pp.params, pp.foot, pp.z_bot, pp.bay_b, pp.w
    ft = params.flange_thickness
    rim_xy = screw_corners(pp, foot, pp.z_split - params.rim_thickness, pp.z_lid_top)
    base_xy = screw_corners(pp, foot, z_bot, z_bot + ft)
    if bay_b is not None:
        r_tap = pp.hw.palm_screw.tap_diameter_mm / 2 + params.pocket_skin + params.pocket_skin_margin
        base_xy = [(x, y) for x, y in base_xy if not (bay_b[0, 0] + w - r_tap < x < bay_b[1, 0] - w + r_tap
                                                      and bay_b[0, 1] + w - r_tap < y < bay_b[1, 1] - w + r_tap)]
    return rim_xy, base_xy


def holes(xy, d, z0=-BIG, z1=BIG):
    """Vertical holes of diameter d at the (x, y) positions."""
    return [cylinder(d / 2, (x, y, z0), (x, y, z1)) for x, y in xy]


def lower_piece(pp, tools, routes, skin, rim_xy, base_xy, rim_st, exits=(), mount_tools=()) -> Part:
    """palm_lower: the box, the abduction housing, its flange rim and the base plate (:func:`holder_boxes`),
    pocketed by the swept regions, hollowed by ``tools``, its screw holes, the guide tubes and the skin tools'
    cut-throughs, the wire exits ``exits`` ((tool, record), :mod:`.wires`) through its floor and the servo
    mounts' wall screws' holes ``mount_tools``; ``rim_st``: the lid screws' stack (:func:`rim_stack`)."""
    params, z_bot, z_split = pp.params, pp.z_bot, pp.z_split
    ft, ps = params.flange_thickness, pp.hw.palm_screw
    rt = params.rim_thickness
    lower_s, islands_lower = pocket(fuse(*(box(*b.T.ravel()) for b in holder_boxes(pp, "palm_lower"))), pp.sweep_tools)
    # screws: the lid's into the rim's tapped holes; the base plate's into the wrist socket (palm layout,
    # tapped: the socket's screws) or through it into the wrist bay's top flange (bay layout)
    base_d = ps.tap_diameter_mm if pp.bay_b is None else ps.clearance_diameter_mm
    lower_s = cut(lower_s, *tools, *holes(rim_xy, ps.tap_diameter_mm, z_split - rt - 1, z_split + 1),
                  *holes(base_xy, base_d, z_bot - 1, z_bot + ft + 1))
    if routes.tubes:   # the guide tubes stand on the floor inside the cavity: after it is cut, then bored
        lower_s = cut(fuse(lower_s, *routes.tubes), *routes.tube_bores)
    if skin:           # pieces of wall the cut-through columns cut off are dropped (like the sweep islands)
        lower_s, islands_skin = pocket(lower_s, skin)
        islands_lower += islands_skin
    if exits or mount_tools:
        lower_s = cut(lower_s, *(t for t, _ in exits), *mount_tools)
    r_boss = ps.head_diameter_mm / 2
    lower_s, webs = cut_webs(lower_s, params, [(x, y, z_split - rt, z_split, r_boss) for x, y in rim_xy]
                             + [(x, y, z_bot, z_bot + ft, r_boss) for x, y in base_xy])
    fast_lower = {ps.key: len(rim_xy) + (len(base_xy) if pp.bay_b is None else 0)}
    lengths = {ps.key: {f"{rim_st.length:g}": len(rim_xy)}} if rim_xy else {}
    return Part("palm_lower", "palm", "pla", 1, lower_s, "palm", on_bed(lower_s, np.eye(4), np.eye(4)),
                {"layout": pp.layout, "screw": ps.key, "wrist_flange": pp.bay_b is None, "z_split_mm": z_split,
                 "sweep_islands_removed_mm3": islands_lower, "fasteners": fast_lower, "fastener_lengths": lengths,
                 "skin_cuts": len(skin), "thin_webs": webs, "cable_holes": routes.cable_holes, "cable_routes": routes.routes,
                 "bay_shift_mm": pp.bay_shift, "wire_exits": [r for _, r in exits]})


def cut_webs(shape, params, screws=()):
    """The piece with its thin webs cut away (see webs.cut_thin_webs) and the record of the cuts; ``screws``:
    (x, y, z0, z1, r) of its screws, whose bosses no cut may cut off."""
    keep = [np.array([[x - r, y - r, z0], [x + r, y + r, z1]]) for x, y, z0, z1, r in screws]
    return cut_thin_webs(shape, params.pocket_skin, params.pocket_skin + params.pocket_skin_margin,
                         params.web_island_max, keep)


def upper_piece(pp, rim_xy, rim_st) -> Part:
    """palm_upper: the lid plate, pocketed, with the finger columns, the lid channels and the rim screws' holes
    (``rim_st``: their stack, :func:`rim_stack`; a counterbore where it has one)."""
    params, foot = pp.params, pp.foot
    fl, ps = params.flange_margin, pp.hw.palm_screw
    lid = box(foot[0, 0] - fl, foot[1, 0] + fl, foot[0, 1] - fl, foot[1, 1] + fl, pp.z_split, pp.z_lid_top)
    lid_tools = [cylinder(pp.geoms[f].channel_diameter / 2, (x, y, pp.z_split - 1), (x, y, pp.bases[f][2]))
                 for f, (x, y) in pp.lines.items()]
    lid_s, islands_lid = pocket(lid, pp.sweep_tools)
    # no swept region leaves the plate thinner than the pocket skin (a feather edge where a sweep leaves it
    # at a shallow angle): cut through there
    lid_s, cut_off = skin_cut(lid_s, pp.z_split, pp.z_lid_top, params.pocket_skin + params.pocket_skin_margin,
                              params.skin_cut_island_max)
    islands_lid += cut_off
    bores = [cylinder(ps.head_diameter_mm / 2 + params.part_clearance / 2, (x, y, pp.z_lid_top - rim_st.recess), (x, y, pp.z_lid_top + 1))
             for x, y in rim_xy] if rim_st.recess > 0 else []
    lid_s = cut(fuse(lid_s, *pp.columns.values()), *pp.column_tools, *lid_tools, *holes(rim_xy, ps.clearance_diameter_mm),
                *bores)
    lid_s, webs = cut_webs(lid_s, params, [(x, y, pp.z_split, pp.z_lid_top, ps.head_diameter_mm / 2) for x, y in rim_xy])
    return Part("palm_upper", "palm", "pla", 1, lid_s, "palm", on_bed(lid_s, np.eye(4), np.eye(4)),
                {"layout": pp.layout, "screw": ps.key, "column_depth_mm": params.column_depth, "thin_webs": webs,
                 "sweep_islands_removed_mm3": islands_lid, "fasteners": {}, "rim_screws": rim_screws(pp, rim_xy, rim_st)})


def _screw_rules(key: str, blind: bool = False):
    """The screw ``key`` (the digits' ISO 4762 catalogue) and the digits' stack rules: for a through pilot (the
    palm screws into a rim or flange), or a blind one (``floor_min`` beyond it: the mounts' wall screws)."""
    from handcad.parts.digits import stack as S
    from handcad.parts.digits.catalogue import screw
    from handcad.parts.digits.params import DigitParams
    dp = DigitParams()
    sc = screw(key)
    return sc, S.Rules(dp.engagement_d * sc.d, dp.tip_clearance_min, dp.floor_min if blind else 0.0, dp.head_wall_min)


def plate_stack(pp, t_clear: float, t_tap: float, what: str):
    """A palm screw's stack (:func:`handcad.parts.digits.stack.solve`) from a plate's face through ``t_clear`` of
    clearance into ``t_tap`` of through pilot; a counterbore only where no series length fits without one."""
    from handcad.parts.digits import stack as S
    sc, rules = _screw_rules(pp.hw.palm_screw.key)
    try:
        return S.solve(sc.key, sc.lengths, t_clear, t_clear, t_clear + t_tap, rules, what=what)
    except InputError:
        return S.solve(sc.key, sc.lengths, t_clear, t_clear, t_clear + t_tap, rules,
                       recess_max=max(0.0, t_clear - rules.head_wall_min), what=what)


def rim_stack(pp):
    """The lid screws' stack: from the lid's top face through the lid into the rim's through pilot."""
    return plate_stack(pp, pp.z_lid_top - pp.z_split, pp.params.rim_thickness, "palm_upper rim screw")


def base_stack(pp):
    """The base plate's screws' stack (wrist-bay layout): from the base plate's top face through it into the
    wrist bay's top flange."""
    return plate_stack(pp, pp.params.flange_thickness, pp.params.bay_flange_thickness, "palm_lower base screw")


def plate_screws(pp, xy, st, z_face: float, clearance: str, into: str) -> list[dict]:
    """Palm screws down from a plate's face at z_face (or its counterbore) through its clearance holes into
    ``into``'s through pilots, in the assembly record's format (:mod:`handcad.check.record`): the rules are
    the digits' (thread engagement >= engagement_d x d, the tip inside the tapped piece); ``st``: their stack
    (:func:`plate_stack`)."""
    sc, rules = _screw_rules(pp.hw.palm_screw.key)
    ps = pp.hw.palm_screw
    return [{"key": sc.key, "d_mm": sc.d, "length_mm": st.length, "head_d_mm": sc.head_d, "head_h_mm": sc.head_h,
             "seat": [round(float(x), 4), round(float(y), 4), round(float(z_face - st.recess), 4)],
             "axis": [0.0, 0.0, -1.0], "body": "palm", "clearance": [clearance], "into": into,
             "rule": "tap", "pilot_d_mm": ps.tap_diameter_mm, "clear_d_mm": ps.clearance_diameter_mm,
             "engagement_min_mm": round(rules.engagement_min, 4), "tip_clearance_min_mm": 0.0,
             "floor_min_mm": 0.0, "head_wall_min_mm": rules.head_wall_min, "driver_d_mm": sc.driver_d,
             "recess_mm": round(st.recess, 4), "stack": st.figures(), "standard": sc.standard} for x, y in xy]


def rim_screws(pp, rim_xy, st) -> list[dict]:
    """The lid's screws: from the lid's top face into the lower piece's rim (:func:`plate_screws`)."""
    return plate_screws(pp, rim_xy, st, pp.z_lid_top, "palm_upper", "palm_lower")


def bay_piece(pp, base_xy, exits=(), mount_tools=()) -> Part:
    """wrist_bay: the box below the palm holding the cable servos, its own flange into the wrist socket and
    a top flange that also reaches under the palm's base plate, tapped for the base plate's screws from above
    (their records: :func:`base_stack`, :func:`plate_screws`; :func:`holder_boxes`), the
    wire exits ``exits`` ((tool, record), :mod:`.wires`) through its floor and the servo mounts' wall screws'
    holes ``mount_tools``."""
    params, z_bot, bay_b, w = pp.params, pp.z_bot, pp.bay_b, pp.w
    ft, ps = params.flange_thickness, pp.hw.palm_screw
    bay_xy = screw_corners(pp, bay_b[:, :2], bay_b[0, 2], bay_b[0, 2] + ft)      # the bay's own flange into the wrist socket
    bay = fuse(*(box(*b.T.ravel()) for b in holder_boxes(pp, "wrist_bay")))
    bay = cut(bay, box(bay_b[0, 0] + w, bay_b[1, 0] - w, bay_b[0, 1] + w, bay_b[1, 1] - w, bay_b[0, 2] + params.palm_floor, z_bot + 1),
              *holes(base_xy, ps.tap_diameter_mm, z_bot - params.bay_flange_thickness - 1, z_bot + 1),
              *holes(bay_xy, ps.tap_diameter_mm, bay_b[0, 2] - 1, bay_b[0, 2] + ft + 1))
    if exits or mount_tools:
        bay = cut(bay, *(t for t, _ in exits), *mount_tools)
    st = base_stack(pp)
    screws = plate_screws(pp, base_xy, st, z_bot + ft, "palm_lower", "wrist_bay")
    return Part("wrist_bay", "wrist_bay", "pla", 1, bay, "palm", on_bed(bay, np.eye(4), np.eye(4)),
                {"layout": pp.layout, "screw": ps.key, "wrist_flange": True,
                 "fasteners": {ps.key: len(base_xy) + len(bay_xy)},
                 "fastener_lengths": {ps.key: {f"{st.length:g}": len(base_xy)}} if base_xy else {},
                 "wire_exits": [r for _, r in exits],
                 "fastenings": [{"id": f"wrist_bay_s{i + 1}", "kind": "screw", "joins": ["palm_lower", "wrist_bay"],
                                 "step": "bay", "screw": sc} for i, sc in enumerate(screws)]})
