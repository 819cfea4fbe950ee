"""Pairs of parts at the open pose (intended contacts, no other overlap) and the cables' routes through the palm
(the thumb cable's last run also against the moving thumb)."""
from __future__ import annotations

import math

import numpy as np

from handcad.check import cable as C
from handcad.check.geometry import aabb, aabb_gap, capsule, overlap_volume
from handcad.check.limits import Limits
from handcad.check.model import Model
from handcad.check.part import cable_diameter_mm
from handcad.check.report import Report
from handcad.check.tendons import capstan_limit
from handcad.core.partset import ENTRY_MIN_ANGLE_DEG


def contact_checks(model: Model, limits: Limits) -> Report:
    rep = Report()
    for (a, b), (lo, hi) in sorted(model.contacts.items()):
        if a not in model.parts or b not in model.parts:
            rep.add("contact_clearance", (a, b), False, None, [lo, hi], "mm", "part missing")
            continue
        ma, mb = model.parts[a].manifold, model.parts[b].manifold
        search = max(hi, 0.0) + 1.0
        if aabb_gap(aabb(ma), aabb(mb)) > search:
            rep.add("contact_clearance", (a, b), False, None, [lo, hi], "mm", f"apart by more than {search:g} mm")
            continue
        vol = overlap_volume(ma, mb)
        gap = 0.0 if vol > 0 else ma.min_gap(mb, search)
        tol = limits.tolerances.contact_mm
        if lo < 0:                                    # interference fit: overlap intended
            ok = gap <= hi + tol
        elif vol > limits.tolerances.collision_mm3:
            ok = False
        else:
            ok = lo - tol <= gap <= hi + tol
        note = f"overlap {vol:.2f} mm3" if vol > 0 else ""
        rep.add("contact_clearance", (a, b), bool(ok), gap, [lo, hi], "mm", note)
    return rep


def static_overlap(model: Model, limits: Limits) -> Report:
    """No two parts intersect at the open pose, except the contact pairs."""
    rep = Report()
    names = list(model.parts)
    boxes = {n: aabb(model.parts[n].manifold) for n in names}
    worst, n_pairs = 0.0, 0
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if (a, b) in model.contacts or aabb_gap(boxes[a], boxes[b]) > 0:
                continue
            n_pairs += 1
            vol = overlap_volume(model.parts[a].manifold, model.parts[b].manifold)
            worst = max(worst, vol)
            if vol > limits.tolerances.collision_mm3:
                rep.add("static_overlap", (a, b), False, vol, limits.tolerances.collision_mm3, "mm3", "open pose")
    if not rep.results:
        rep.add("static_overlap", (), True, worst, limits.tolerances.collision_mm3, "mm3",
                f"{n_pairs} pairs with touching boxes at the open pose")
    return rep


def cable_route_checks(model: Model, limits: Limits) -> Report:
    """The cables' routes through the palm (a part's meta ``cable_routes``: [{servo, points (world polyline
    at the open pose), fleet_angle_deg, fleet_limit_deg, entry_face_angle_deg?}]): every straight run, a
    capsule of the cable's radius, cuts no part (servo bodies, pulleys, hub and palm pieces included); the
    run off the pulley stays inside the fleet-angle limit; the thumb cable meets its entry face steeply
    enough not to cut the metacarpal."""
    import manifold3d
    rep = Report()
    boxes = {n: aabb(g.manifold) for n, g in model.parts.items() if g.mesh_world is not None}
    for owner, g in model.parts.items():
        for route in g.meta.get("cable_routes") or []:
            label = f"{route['servo']} cable"
            cable = cable_diameter_mm(g.meta)
            if cable is None:
                rep.add("cable_route", (owner,), False, None, "cable diameter", "", f"{label}: no hardware table")
                continue
            pts = np.asarray(route["points"], dtype=float)
            caps = [capsule(pts[i], pts[i + 1], cable / 2.0) for i in range(len(pts) - 1)]
            tool = manifold3d.Manifold.batch_boolean(caps, manifold3d.OpType.Add) if len(caps) > 1 else caps[0]
            tb = aabb(tool)
            cuts = {n: overlap_volume(tool, model.parts[n].manifold) for n, b in boxes.items() if aabb_gap(tb, b) == 0.0}
            worst = max(cuts.values(), default=0.0)
            hit = tuple(sorted(n for n, v in cuts.items() if v > limits.tolerances.collision_mm3)) or (owner,)
            rep.add("cable_route", hit, worst <= limits.tolerances.collision_mm3, worst, limits.tolerances.collision_mm3,
                    "mm3 cut", f"{label}: {len(pts) - 1} straight runs, a {cable:g} mm cable, against every part")
            wrap, mu, src = route_wrap(model, route, pts)
            lim = capstan_limit()
            if mu is not None and lim is not None:
                factor = math.exp(mu * wrap)
                rep.add("tendon_wrap", (owner,), factor <= lim, factor, lim, "x",
                        f"{label}: wrap {math.degrees(wrap):.1f} deg from the pulley to its first joint, mu {mu:g} ({src})")
            bore = float(route.get("bore_radius_mm", cable / 2 + BEND_HOLE_MM))
            for i, held, vol in bends_held(model, pts, bore, limits):
                rep.add("cable_bend_held", (owner,), held, vol, BEND_HELD_MIN_MM3, "mm3 of guide",
                        f"{label}: point {i} turns {math.degrees(C.turn_angle(pts[i - 1], pts[i], pts[i + 1])):.1f} deg; the palm's material within "
                        f"{bore + limits.guide_contact_mm:g} mm of it (its bore's radius and the contact margin) on the "
                        "inside of the turn")
            if "fleet_angle_deg" in route:
                fa, fl = float(route["fleet_angle_deg"]), float(route["fleet_limit_deg"])
                rep.add("cable_fleet_angle", (owner,), fa <= fl, fa, fl, "deg", f"{label}: off the pulley, out of the groove plane")
            if "entry_face_angle_deg" in route:
                ea = float(route["entry_face_angle_deg"])
                rep.add("cable_entry_angle", (owner,), ea >= ENTRY_MIN_ANGLE_DEG, ea, ENTRY_MIN_ANGLE_DEG, "deg",
                        f"{label}: onto the metacarpal's entry face")
            if route["servo"] == "thumb_flexion" and model.design is not None and len(pts) >= 2:
                worst_m, where, n_poses = thumb_run_motion(model, pts[-2], pts[-1], cable, limits)
                tol = limits.tolerances.collision_mm3
                rep.add("cable_route_thumb_motion", (owner,), worst_m <= tol, worst_m, tol, "mm3 cut",
                        f"{label}: its last run (guide to the metacarpal's entry) against the thumb's parts at "
                        f"{n_poses} poses (abductions over the range, open and closed)" + (f"; worst at {where}" if where else ""))
                lo, hi, n, span = abduction_span(model.design, pts[-2], pts[-1], limits.abduction_samples)
                lim = limits.tendon_length_max_mm
                rep.add("tendon_length_abduction", (owner,), span <= lim, span, lim, "mm",
                        f"{label}: from its last palm guide to the metacarpal's entry, {n} abductions over the "
                        f"range, {lo:.2f}..{hi:.2f} mm")
    return rep


BEND_HOLE_MM = 0.35        # a route without its bore's radius: the cable + 0.7 mm (params.cable_channel_clearance)
BEND_HELD_MIN_MM3 = 1e-3   # guide material on the inside of a turn, at least


def route_wrap(model: Model, route, pts) -> tuple[float, float | None, str]:
    """(total turning angle rad, mu, its source) of a palm route from its pulley to the digit's first joint:
    its points' turns and, for the thumb cable, its way in (the turn onto the metacarpal's recorded cable line
    and along it: the chimney's mouth and the root's bend)."""
    from handcad.core import templates
    line = list(pts)
    if route["servo"] == "thumb_flexion":
        way = next((c["points"] for g in model.parts.values() if str(g.body) == "thumb_link1"
                    for c in (g.meta.get("channels") or []) if c.get("points")), None)
        if way is not None:
            line += [np.asarray(p, float) for p in way[1:]]
    total, _ = C.wrap(line)
    try:
        hw = templates.load("hardware")
        key = hw["defaults"]["cable"]
        return total, float(hw["cable"][key]["friction_on_pla"]), f"hardware.toml [cable.{key}] friction_on_pla"
    except (KeyError, TypeError, ValueError):
        return total, None, ""


def bends_held(model: Model, pts, bore_r: float, limits: Limits) -> list:
    """Every interior point of a route where it turns more than TURN_FREE_DEG: [(index, held, volume)]; held
    when the palm's parts (body "palm") have material within bore_r + GUIDE_CONTACT_MM of the point (the route's
    points run on its bores' axes) on the inside of the turn (the half-space towards the turn's centre): a
    hole's edge, a tube's mouth, a lid channel. A turn in the air (no guide) is not held."""
    import manifold3d
    out = []
    palm = [g.manifold for g in model.parts.values() if g.mesh_world is not None and g.body == "palm"]
    for i in range(1, len(pts) - 1):
        if math.degrees(C.turn_angle(pts[i - 1], pts[i], pts[i + 1])) <= limits.turn_free_deg:
            continue
        u = (pts[i] - pts[i - 1]) / np.linalg.norm(pts[i] - pts[i - 1])
        v = (pts[i + 1] - pts[i]) / np.linalg.norm(pts[i + 1] - pts[i])
        n = v - u
        n /= np.linalg.norm(n)
        rho = bore_r + limits.guide_contact_mm
        ball = manifold3d.Manifold.sphere(rho, 24).translate(tuple(pts[i]))
        half = ball.trim_by_plane(tuple(float(c) for c in n), float(n @ pts[i]))
        lo, hi = aabb(half)
        vol = sum(overlap_volume(half, m) for m in palm if aabb_gap((lo, hi), aabb(m)) == 0.0)
        out.append((i, vol >= BEND_HELD_MIN_MM3, vol))
    return out


def thumb_run_motion(model: Model, guide, entry, cable: float, limits: Limits) -> tuple[float, str, int]:
    """The cable (a capsule of its radius) from the palm-fixed guide to the entry against the thumb's parts
    moved to every abduction of :data:`~handcad.check.limits.ABDUCTION_SAMPLES` over the range, the thumb open
    and closed: (worst cut mm3, where, poses)."""
    from handcad.check.posed import Posed, thumb_pose
    from handcad.design import poses
    d = model.design
    names = [n for n, g in model.parts.items() if g.mesh_world is not None and str(g.body).startswith("thumb")]
    if not names:
        return 0.0, "", 0
    tool = capsule(np.asarray(guide, float), np.asarray(entry, float), cable / 2.0)
    tb = aabb(tool)
    posed = Posed(model, names)
    op = poses.Pose.open(d)
    worst, where, n = 0.0, "", 0
    for a in np.linspace(*d.joint_ranges.thumb_abduction, max(limits.abduction_samples, 2)):
        for f in d.joint_ranges.thumb_flexion:
            at = posed.at(poses.body_transforms(d, thumb_pose(op, a, f)))
            n += 1
            for name, (m, box) in at.items():
                if aabb_gap(tb, box) == 0.0:
                    v = overlap_volume(tool, m)
                    if v > worst:
                        worst, where = v, f"{name}, abduction {a:g} deg, flexion {f:g} deg"
    return worst, where, n


def abduction_span(design, guide, entry, samples: int) -> tuple[float, float, int, float]:
    """The free run from a palm-fixed guide point to the thumb's cable entry (world, at the open abduction) as
    the thumb abducts over its range (the entry moves with the metacarpal): (shortest, longest, samples, span)
    mm. Zero only for an entry on the abduction axis."""
    from handcad.design.poses import metacarpal_frame, open_abduction
    M0 = np.linalg.inv(metacarpal_frame(design, open_abduction(design)))
    e = M0 @ np.append(np.asarray(entry, float), 1.0)
    g = np.asarray(guide, float)
    n = max(int(samples), 2)
    ls = [float(np.linalg.norm(g - (metacarpal_frame(design, a) @ e)[:3]))
          for a in np.linspace(*design.joint_ranges.thumb_abduction, n)]
    return min(ls), max(ls), n, max(ls) - min(ls)
