"""The motion checks: every finger open -> closed and the thumb over its abduction x flexion grid, as
rigid bodies (``poses.body_transforms``): collisions, neighbour and palm gaps; then pinch and grasp size."""
from __future__ import annotations

import numpy as np

from handcad.check.geometry import aabb_gap, overlap_volume
from handcad.check.grasp import grasp_size, pinch_check
from handcad.check.limits import Limits
from handcad.check.model import Model
from handcad.check.posed import Posed, thumb_pose
from handcad.check.report import Report
from handcad.core.partset import is_deformable
from handcad.design import poses as design_poses
from handcad.design.poses import allowed_touch, closing_sweep
from handcad.design.profile import FINGERS


def _finger_of(body: str) -> str | None:
    for f in FINGERS:
        if body.startswith(f + "_"):
            return f
    return None


def _relkey(Ta, Tb):
    return np.round(np.linalg.inv(Ta) @ Tb, 5).tobytes()


def motion_checks(model: Model, limits: Limits, poses=design_poses) -> Report:
    """Sweeps of the fingers and the thumb: collisions, gaps, pinch and grasp size."""
    rep = Report()
    d = model.design
    P = poses.Pose
    open_ = P.open(d)
    rigid = [n for n, g in model.parts.items() if not is_deformable(g) and g.mesh_world is not None]
    posed = Posed(model, rigid)
    jr = d.joint_ranges
    n = max(int(limits.sweep_steps), 2)
    sweeps = [("fingers", label, pose) for label, pose in closing_sweep(open_, P.closed(d), n)]
    for a in np.linspace(*jr.thumb_abduction, limits.thumb_grid):
        for f in np.linspace(*jr.thumb_flexion, limits.thumb_grid):
            sweeps.append(("thumb", f"thumb abd {a:.0f} flex {f:.0f}", thumb_pose(open_, a, f)))

    bodies = sorted({model.parts[p].body for p in rigid})
    pair_worst = {}                 # (a, b) -> (volume, pose label)
    done = set()
    gaps = {}                       # label -> (gap, pose)
    n_bool = 0
    for kind, label, pose in sweeps:
        T = {b: np.asarray(M, float) for b, M in poses.body_transforms(d, pose).items()}
        at = posed.at(T)
        for i, a in enumerate(rigid):
            ga = model.parts[a]
            for b in rigid[i + 1:]:
                gb = model.parts[b]
                # contact pairs on different bodies may touch (<= tolerance) but not interpenetrate
                if ga.body == gb.body or allowed_touch(ga.body, gb.body):
                    continue
                Ta, Tb = T.get(ga.body, np.eye(4)), T.get(gb.body, np.eye(4))
                key = (a, b, _relkey(Ta, Tb))
                if key in done:
                    continue
                done.add(key)
                (ma, boxa), (mb, boxb) = at[a], at[b]
                if aabb_gap(boxa, boxb) > 0:
                    continue
                n_bool += 1
                vol = overlap_volume(ma, mb)
                if vol > pair_worst.get((a, b), (0.0, ""))[0]:
                    pair_worst[(a, b)] = (vol, label)
        # gaps between neighbour fingers and between fingers and the palm, per body
        by_body = {}
        for p in rigid:
            by_body.setdefault(model.parts[p].body, []).append(p)
        for k in range(len(FINGERS) - 1):
            fa, fb = FINGERS[k], FINGERS[k + 1]
            _gap_update(gaps, f"finger_gap {fa}-{fb}", (fa, fb), at, by_body,
                        [b for b in bodies if _finger_of(b) == fa], [b for b in bodies if _finger_of(b) == fb],
                        limits, label)
        for f in FINGERS:
            _gap_update(gaps, f"finger_palm_gap {f}_link2-palm", (f"{f}_link2", "palm"), at, by_body,
                        [f"{f}_link2"], ["palm"], limits, label)
    collided = {k: v for k, v in pair_worst.items() if v[0] > limits.tolerances.collision_mm3}
    for (a, b), (vol, label) in sorted(collided.items()):
        rep.add("motion_collision", (a, b), False, vol, limits.tolerances.collision_mm3, "mm3",
                f"{model.parts[a].body} x {model.parts[b].body} at {label}")
    if not collided:
        worst = max((v[0] for v in pair_worst.values()), default=0.0)
        rep.add("motion_collision", (), True, worst, limits.tolerances.collision_mm3, "mm3",
                f"{len(sweeps)} poses, {n_bool} boolean tests")
    hit_bodies = {frozenset((model.parts[a].body, model.parts[b].body)) for a, b in collided}
    for name, (gap, who, label, ba, bb) in sorted(gaps.items()):
        check = name.split(" ")[0]
        hit = any(frozenset((x, y)) in hit_bodies for x in ba for y in bb)
        capped = gap >= limits.gap_search_mm
        note = f">= {limits.gap_search_mm:g} (search length)" if capped else f"closest at {label}"
        rep.add(check, who, not hit, gap, "no collision", "mm", note + ("; they collide" if hit else ""))
    rep.info["motion"] = {"poses": len(sweeps), "boolean_tests": n_bool}
    rep.extend(pinch_check(model, limits, poses, posed))
    rep.extend(grasp_size(model, limits, poses, posed))
    return rep


def _gap_update(gaps, name, who, at, by_body, bodies_a, bodies_b, limits, label):
    pa = [p for b in bodies_a for p in by_body.get(b, [])]
    pb = [p for b in bodies_b for p in by_body.get(b, [])]
    if not pa or not pb:
        return
    best = gaps.get(name, (limits.gap_search_mm,))[0]
    for a in pa:
        for b in pb:
            (ma, boxa), (mb, boxb) = at[a], at[b]
            if aabb_gap(boxa, boxb) >= best:
                continue
            g = ma.min_gap(mb, best)
            if g < best:
                best = g
                gaps[name] = (g, who, label, tuple(bodies_a), tuple(bodies_b))
    gaps.setdefault(name, (best, who, label, tuple(bodies_a), tuple(bodies_b)))
