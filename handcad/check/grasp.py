"""Pinch (index and middle tips can meet the thumb tip) and grasp size (the largest cylinder between the
real finger and thumb pads and the palm, beside the kinematic d_max,obj and the paper's figures)."""
from __future__ import annotations

import math

import numpy as np

from handcad.check.geometry import overlap_volume
from handcad.check.limits import Limits
from handcad.check.model import Model
from handcad.design.poses import PINCH_FINGERS
from handcad.check.posed import Posed, body_manifold, finger_pose, thumb_pose
from handcad.check.report import Report
from handcad.design import kinematics as K
from handcad.design import objective as H
from handcad.design.context import context_of

FINGER_THICKNESS_MM = 8.0        # real finger thickness (grasp size)
THUMB_THICKNESS_MM = 10.0        # real thumb thickness (grasp size)
PAPER_GRASP_MM = {"unassisted": 107.0, "assisted": 128.0, "theory": 126.0}
PAPER_GRASP_TEXT = (f"paper {PAPER_GRASP_MM['unassisted']:.0f} unassisted / {PAPER_GRASP_MM['assisted']:.0f} "
                    f"assisted / {PAPER_GRASP_MM['theory']:.0f} theory")


def pinch_check(model: Model, limits: Limits, poses, posed: Posed) -> Report:
    """Index and middle tips can meet the thumb tip: the smallest gap over candidate poses.

    Candidates come from the kinematics: over a grid of thumb (abduction,
    flexion) and finger (q1, q2) within their ranges, the few poses whose
    kinematic tips come closest to the sum of half thicknesses.
    """
    rep = Report()
    d = model.design
    jr = d.joint_ranges
    open_ = poses.Pose.open(d)
    a = np.linspace(*jr.thumb_abduction, 19)
    fl = np.linspace(*jr.thumb_flexion, 19)
    A, F = np.meshgrid(a, fl, indexing="ij")
    tips_t = K.thumb_points(d, A.ravel(), F.ravel())[:, -1]              # (m, 3)
    q1 = np.linspace(*jr.finger_proximal, 23)
    q2 = np.linspace(*jr.finger_distal, 25)
    Q1, Q2 = np.meshgrid(q1, q2, indexing="ij")
    target = 0.5 * (FINGER_THICKNESS_MM + THUMB_THICKNESS_MM)
    for f in PINCH_FINGERS:
        tips_f = K.finger_points(d, f, Q1.ravel(), Q2.ravel())[:, -1]      # (k, 3)
        if "thumb_link2" not in {g.body for g in model.parts.values()} or \
                f"{f}_link2" not in {g.body for g in model.parts.values()}:
            rep.add("pinch", (f"{f}_link2", "thumb_link2"), False, None, limits.pinch_gap_max_mm, "mm", "bodies missing")
            continue
        dist = np.linalg.norm(tips_f[:, None, :] - tips_t[None, :, :], axis=-1)
        score = np.abs(dist - target)
        best = np.argsort(score, axis=None)[:6]
        gmin, where = math.inf, ""
        for idx in best:
            kf, kt = np.unravel_index(idx, score.shape)
            pose = finger_pose(thumb_pose(open_, A.ravel()[kt], F.ravel()[kt]), f, Q1.ravel()[kf], Q2.ravel()[kf])
            T = poses.body_transforms(d, pose)
            at = posed.at(T)
            mf, mt = body_manifold(model, at, f"{f}_link2"), body_manifold(model, at, "thumb_link2")
            g = 0.0 if overlap_volume(mf, mt) > 0 else mf.min_gap(mt, limits.gap_search_mm)
            if g < gmin:
                gmin = g
                where = (f"thumb abd {A.ravel()[kt]:.0f} flex {F.ravel()[kt]:.0f}, {f} q1 {Q1.ravel()[kf]:.0f} "
                         f"q2 {Q2.ravel()[kf]:.0f}")
            if gmin == 0.0:
                break
        rep.add("pinch", (f"{f}_link2", "thumb_link2"), gmin <= limits.pinch_gap_max_mm, gmin,
                limits.pinch_gap_max_mm, "mm", where)
    return rep


def _dmax_poses(d):
    """Kinematic d_max,obj poses (MODEL-NOTES): per finger (thumb abduction, finger q2), thumb open."""
    out = {}
    beta = d.thumb.theta_2t + d.thumb.theta_4t
    for f in PINCH_FINGERS:
        out[f] = (-90.0 - K.orientation_deg(d, f), 90.0 - beta)
    return out


def kinematic_d_max(design) -> dict:
    """The design's kinematic d_max,obj as ``{"d_max_obj_mm": mm}``: the objective stored in its opt.json,
    else worked out by the objective model (:mod:`handcad.design.objective`: the paper's design stores
    none); ``{"error": why}`` when it cannot be had."""
    try:
        stored = (design.objective or {}).get("d_max_obj_mm")
        if stored is not None:
            return {"d_max_obj_mm": float(stored)}
        return H.report(design, context_of(design))
    except Exception as err:       # noqa: BLE001 - the figure is informative; name why it is missing
        return {"error": f"{type(err).__name__}: {err}"}


def grasp_size(model: Model, limits: Limits, poses, posed: Posed) -> Report:
    """Largest cylinder between the real finger and thumb pads and the palm, at the d_max,obj pose.

    At the pose of the kinematic d_max,obj (thumb open and parallel to the
    finger, finger tilted in its distal joint) the figure is the smaller of
    the free distance between the finger's and the thumb's distal bodies and
    twice the distance from the midpoint of the two tips to the palm body.
    """
    rep = Report()
    d = model.design
    kin = kinematic_d_max(d)
    open_ = poses.Pose.open(d)
    figures = {}
    mp = body_manifold(model, posed.at(poses.body_transforms(d, open_)), "palm")     # the palm never moves
    if mp is not None and mp.is_empty():          # a palm part that is not a closed mesh (its own check fails)
        mp = None
    palm_pts = _samples(mp) if mp is not None else None
    for f, (abd, q2) in _dmax_poses(d).items():
        pose = finger_pose(thumb_pose(open_, abd, 0.0), f, 0.0, q2)
        at = posed.at(poses.body_transforms(d, pose))
        mf, mt = body_manifold(model, at, f"{f}_link2"), body_manifold(model, at, "thumb_link2")
        if mf is None or mt is None or mp is None:
            continue
        tip_f = K.finger_points(d, f, 0.0, q2)[-1]
        tip_t = K.thumb_points(d, abd, 0.0)[-1]
        span = _surface_distance(mf, mt)
        mid = 0.5 * (tip_f + tip_t)
        two_r = 2.0 * float(np.min(np.linalg.norm(palm_pts - mid, axis=1)))
        figures[f] = {"span_mm": span, "two_r_palm_mm": two_r, "d_mm": min(span, two_r)}
    if not figures:
        rep.add("grasp_size", (), False, None, "> 0", "mm", "finger, thumb or palm bodies missing")
        return rep
    d_geom = min(v["d_mm"] for v in figures.values())
    d_kin = kin.get("d_max_obj_mm")
    note = ("kinematic d_max,obj " + (f"{d_kin:.1f} mm" if d_kin is not None else kin.get("error", "n/a"))
            + (f" (minus thickness {d_kin - 0.5 * (FINGER_THICKNESS_MM + THUMB_THICKNESS_MM):.1f})" if d_kin else "")
            + "; " + PAPER_GRASP_TEXT)
    rep.add("grasp_size", tuple(f"{f}_link2" for f in figures) + ("thumb_link2",),
            bool(math.isfinite(d_geom) and d_geom > 0), d_geom, "> 0", "mm", note)
    rep.info["grasp"] = {"geometry_mm": d_geom, "by_finger": figures, "kinematic_d_max_obj_mm": d_kin,
                         "kinematic_minus_thickness_mm": (d_kin - 0.5 * (FINGER_THICKNESS_MM + THUMB_THICKNESS_MM))
                         if d_kin is not None else None, "paper_mm": PAPER_GRASP_MM}
    return rep


GRASP_SAMPLES = 20000   # surface samples per body for the grasp-size distances (about 0.5 mm apart)


def _samples(man, n=GRASP_SAMPLES) -> np.ndarray:
    import trimesh

    from handcad.core.mesh import from_manifold
    mesh = from_manifold(man)
    pts, _ = trimesh.sample.sample_surface(mesh, n, seed=0)
    return np.vstack([pts, mesh.vertices])


def _surface_distance(ma, mb) -> float:
    """Smallest distance between two bodies' surfaces (sampled; 0 when they overlap)."""
    from scipy.spatial import cKDTree
    if (ma ^ mb).volume() > 0:
        return 0.0
    d, _ = cKDTree(_samples(mb)).query(_samples(ma), k=1)
    return float(d.min())
