"""The tendons of the assembly record: route, bends, wrap, length over the motions, anchors and tensioner.

``tendon_route``
    every straight run and guide arc of the path (:mod:`handcad.check.cable`), a capsule of the cable's
    radius, cuts no part beyond the collision tolerance.
``bend_radius`` / ``bend_support``
    per guide: its radius >= :data:`~handcad.check.limits.BEND_RADIUS_CABLE_D` cable diameters (its arc
    fits between its neighbours and its centre agrees with the record); measured: from every interior
    point of the arc the guide part's surface lies within cable_d / 2 +
    :data:`~handcad.check.limits.GUIDE_CONTACT_MM` towards the arc's centre. A turn of more than
    :data:`~handcad.check.limits.TURN_FREE_DEG` at a point without a guide fails ``bend_radius``.
``tendon_wrap``
    capstan factor e^(mu * wrap) over the sum of the turning angles; limit ``capstan_factor_max`` of
    templates/materials.toml ``[tendon]``.
``tendon_length_abduction``
    tendons with ``abduction_invariant``: the path length with every point moved by its body over
    :data:`~handcad.check.limits.ABDUCTION_SAMPLES` abductions of the thumb's range, fingers open:
    max - min <= :data:`~handcad.check.limits.TENDON_LENGTH_MAX_MM`.
``tendon_length_poses``
    the length does not change when the other digits (those the tendon does not drive, :func:`own_digits`)
    close (each finger alone; the thumb flexes and abducts to both ends of its range): max |change| <= the
    same limit. A point on another digit's body (a route through its link) couples them.
``tendon_anchor``
    the pulley and tip anchors: the anchor hole (a cylinder of d_mm from a to b) is free of its part's
    material and lies inside the part's box.
``tensioner_travel``
    the tension block moved along its axis in steps up to ``travel_mm`` cuts its host no more than the
    tolerance, and travel_mm >= need_mm.
``tendon_excursion``
    the line its digit takes in closing (the path's length at the open pose less at the closed one, the
    bodies moved as the motion checks move them) against what the pulley winds in over the travel the
    servo is commanded (its meta's ``radius_mm`` x ``travel_used_deg``; the note gives the servo's whole
    travel too). Only where the servo's pulley records them (the test stand-ins' pulleys do not).
"""
from __future__ import annotations

import math

import numpy as np

from handcad.check import cable as C
from handcad.check.geometry import aabb, aabb_gap, capsule
from handcad.check.posed import finger_pose, thumb_pose
from handcad.check.probe import Local, box_of, cut_volume, cylinder, union
from handcad.check.report import Report
from handcad.core import templates
from handcad.design.profile import FINGERS


def digit_of(body: str) -> str | None:
    if body.startswith("thumb"):
        return "thumb"
    return next((f for f in FINGERS if body.startswith(f + "_")), None)


def own_digits(t) -> set:
    """The digits a tendon drives: those its servo or id names (ring_pinky: ring and pinky); else the digits
    its points lie on."""
    named = {d for d in (*FINGERS, "thumb") if d in f"{t.servo} {t.id}"}
    return named or {digit_of(b) for b in t.bodies} - {None}


def radii(t) -> list:
    return [None if g is None else g.radius + t.cable_d / 2.0 for g in t.guides]


def capstan_limit() -> float | None:
    try:
        return float(templates.load("materials")["tendon"]["capstan_factor_max"])
    except (KeyError, TypeError, ValueError):
        return None


def route_check(t, model, limits) -> Report:
    rep = Report()
    line, _ = C.path(t.points, radii(t))
    tool = union([capsule(line[i], line[i + 1], t.cable_d / 2.0, 16) for i in range(len(line) - 1)
                  if np.linalg.norm(line[i + 1] - line[i]) > 1e-6])
    box = aabb(tool)
    cuts = {n: cut_volume(tool, g.manifold) for n, g in model.parts.items()
            if g.mesh_world is not None and aabb_gap(box, aabb(g.manifold)) == 0.0}
    tol = limits.tolerances.collision_mm3
    bad = sorted(n for n, v in cuts.items() if v > tol)
    rep.add("tendon_route", (t.id, *bad), not bad, max(cuts.values(), default=0.0), tol, "mm3 cut",
            f"{len(t.points) - 1} runs, {sum(g is not None for g in t.guides)} guide arcs, a {t.cable_d:g} mm cable"
            + (f": cuts {', '.join(bad)}" if bad else ""))
    return rep


def _support(t, f, guide, model, limits) -> float:
    """The largest distance from the arc's interior points to the guide's surface, towards the centre."""
    arc = f.arc[1:-1] if len(f.arc) > 2 else f.arc
    lo, hi = box_of(np.vstack([arc, [f.centre]]), f.radius + 1.0)
    local = Local(model.parts[guide.part].manifold, lo, hi)
    worst = 0.0
    for p in arc:
        h = local.hits(p, f.centre - p, f.radius + 0.5)
        if local.inside([p])[0]:
            d = 0.0
        else:
            d = next((s for s, c in h if c < 0), math.inf)
        worst = max(worst, d)
    return worst


def bend_checks(t, model, limits) -> Report:
    rep = Report()
    _, fillets = C.path(t.points, radii(t))
    by_index = {f.index: f for f in fillets}
    need = limits.bend_radius_cable_d * t.cable_d
    for i, g in enumerate(t.guides):
        if i in (0, len(t.points) - 1):
            continue
        turn = C.turn_angle(t.points[i - 1], t.points[i], t.points[i + 1])
        if g is None:
            if math.degrees(turn) > limits.turn_free_deg:
                rep.add("bend_radius", (t.id,), False, 0.0, need, "mm",
                        f"point {i} turns {math.degrees(turn):.1f} deg with no guide (a sharp edge)")
            continue
        f = by_index.get(i)
        who = (t.id, g.part)
        if f is None:
            rep.add("bend_radius", who, g.radius >= need, g.radius, need, "mm", f"point {i}: straight through the guide")
            continue
        off = float(np.linalg.norm(f.centre - g.centre))
        problems = [s for s, bad in (("its arc does not fit between its neighbours", not f.fits),
                                     (f"recorded centre {off:.2f} mm off the fillet's", off > limits.guide_centre_mm)) if bad]
        rep.add("bend_radius", who, g.radius >= need and not problems, g.radius, need, "mm",
                f"point {i} turns {math.degrees(turn):.1f} deg round {g.part}" + "".join(f"; {p}" for p in problems))
        if g.part not in model.parts:
            rep.add("bend_support", who, False, None, t.cable_d / 2 + limits.guide_contact_mm, "mm", "no guide part")
            continue
        worst = _support(t, f, g, model, limits)
        lim = t.cable_d / 2.0 + limits.guide_contact_mm
        rep.add("bend_support", who, worst <= lim, worst if math.isfinite(worst) else None, lim, "mm",
                f"point {i}: the guide's surface under the cable's arc" + ("" if math.isfinite(worst) else ": missing"))
    return rep


def wrap_check(t, limits) -> Report:
    rep = Report()
    total, _ = C.wrap(t.points)
    factor = math.exp(t.mu * total)
    lim = capstan_limit()
    note = f"wrap {math.degrees(total):.1f} deg, mu {t.mu:g} ({t.mu_source or 'no source'})"
    if lim is None:
        rep.add("tendon_wrap", (t.id,), False, factor, None, "x", note + "; no [tendon] capstan_factor_max in templates")
    else:
        rep.add("tendon_wrap", (t.id,), factor <= lim, factor, lim, "x", note)
    return rep


def length_at(t, design, poses, pose) -> float:
    T = poses.body_transforms(design, pose)
    pts = [(np.asarray(T.get(b, np.eye(4)), float) @ np.append(p, 1.0))[:3] for p, b in zip(t.points, t.bodies)]
    return C.length(C.path(pts, radii(t))[0])


def length_checks(t, model, limits, poses) -> Report:
    rep = Report()
    d = model.design
    op = poses.Pose.open(d)
    base = length_at(t, d, poses, op)
    lim = limits.tendon_length_max_mm
    jr = d.joint_ranges
    if t.abduction_invariant:
        ls = [length_at(t, d, poses, thumb_pose(op, a, op.thumb_flexion))
              for a in np.linspace(*jr.thumb_abduction, max(limits.abduction_samples, 2))]
        span = max(ls) - min(ls)
        rep.add("tendon_length_abduction", (t.id,), span <= lim, span, lim, "mm",
                f"{len(ls)} abductions {jr.thumb_abduction[0]:g}..{jr.thumb_abduction[1]:g} deg, "
                f"length {min(ls):.2f}..{max(ls):.2f} mm")
    own = own_digits(t)
    closed = poses.Pose.closed(d)
    moves = [(f"{f} closed", finger_pose(op, f, *closed.fingers[f])) for f in FINGERS if f not in own]
    if "thumb" not in own:
        moves += [("thumb flexed", thumb_pose(op, op.thumb_abduction, closed.thumb_flexion))]
        moves += [(f"thumb abducted {a:g}", thumb_pose(op, a, op.thumb_flexion)) for a in jr.thumb_abduction]
    if moves:
        ch = [(abs(length_at(t, d, poses, p) - base), label) for label, p in moves]
        worst, where = max(ch)
        rep.add("tendon_length_poses", (t.id,), worst <= lim, worst, lim, "mm",
                f"length {base:.2f} mm open; {len(moves)} motions of the other digits, worst: {where}")
    return rep


def anchor_checks(t, model, limits) -> Report:
    rep = Report()
    for label, a in (("pulley", t.anchor_pulley), ("tip", t.anchor_tip)):
        if a is None or a.part not in model.parts:
            rep.add("tendon_anchor", (t.id,), False, None, "an anchor", "",
                    f"no {label} anchor" + (f" ({a.part} not in the set)" if a else ""))
            continue
        man = model.parts[a.part].manifold
        cut = cut_volume(cylinder(a.a, a.b, a.d / 2.0), man)
        lo, hi = aabb(man)
        slack = limits.tolerances.mesh_mm
        inside = all(np.all(p >= lo - slack) and np.all(p <= hi + slack) for p in (a.a, a.b))
        ok = cut <= limits.tolerances.collision_mm3 and inside
        rep.add("tendon_anchor", (t.id, a.part), ok, cut, limits.tolerances.collision_mm3, "mm3 cut",
                f"{label} anchor hole d {a.d:g} x {np.linalg.norm(a.b - a.a):.1f} mm"
                + ("" if inside else "; it leaves the part's box"))
    return rep


def tensioner_check(t, model, limits) -> Report:
    rep = Report()
    k = t.tensioner
    if k is None or k["part"] not in model.parts or not all(h in model.parts for h in k["host"]):
        rep.add("tensioner_travel", (t.id,), False, None, "a tensioner", "mm", "no tensioner (or its parts are missing)")
        return rep
    block = model.parts[k["part"]].manifold
    host = union([model.parts[h].manifold for h in k["host"]])
    cuts = [(cut_volume(block.translate(tuple(k["axis"] * s)), host), s) for s in np.linspace(0, k["travel_mm"], 7)]
    worst, at = max(cuts)
    tol = limits.tolerances.collision_mm3
    ok = worst <= tol and k["travel_mm"] >= k["need_mm"]
    rep.add("tensioner_travel", (t.id, k["part"]), ok, k["travel_mm"], k["need_mm"], "mm",
            f"in {', '.join(k['host'])}; worst cut {worst:.2f} mm3 at {at:.1f} mm" + ("" if worst <= tol else " (blocked)"))
    return rep


def excursion_check(t, model, limits, poses) -> Report:
    rep = Report()
    pul = model.parts.get(f"pulley_{t.servo}")
    meta = pul.meta if pul is not None else {}
    if "radius_mm" not in meta or "travel_used_deg" not in meta:
        return rep
    d = model.design
    need = length_at(t, d, poses, poses.Pose.open(d)) - length_at(t, d, poses, poses.Pose.closed(d))
    r = float(meta["radius_mm"])
    have = math.radians(float(meta["travel_used_deg"])) * r
    full = math.radians(float(meta.get("servo_travel_deg", meta["travel_used_deg"]))) * r
    rep.add("tendon_excursion", (t.id, f"pulley_{t.servo}"), need <= have + 1e-6, need, have, "mm",
            f"closing takes {need:.2f} mm of line; the {r:.2f} mm pulley winds in {have:.2f} mm over the "
            f"{float(meta['travel_used_deg']):.0f} deg commanded ({full:.2f} mm over the servo's whole travel)")
    return rep


def tendon_checks(model, assembly, limits, poses) -> Report:
    rep = Report()
    info = {}
    for t in assembly.tendons:
        total, _ = C.wrap(t.points)
        info[t.id] = {"wrap_deg": math.degrees(total), "capstan_factor": math.exp(t.mu * total)}
        rep.extend(route_check(t, model, limits))
        rep.extend(bend_checks(t, model, limits))
        rep.extend(wrap_check(t, limits))
        rep.extend(length_checks(t, model, limits, poses))
        rep.extend(anchor_checks(t, model, limits))
        rep.extend(tensioner_check(t, model, limits))
        rep.extend(excursion_check(t, model, limits, poses))
    rep.info["tendons"] = info
    return rep
