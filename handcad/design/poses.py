"""Poses and the rigid-body motions of a hand design (numpy only, no CAD kernel).

Bodies (:data:`BODIES`): "palm" (palm pieces, servos, mounts, pulleys), "<finger>_link1",
"<finger>_link2" (the strip and the PET insert are drawn straight with
link 1: they bend), "thumb_base" and "thumb_link1" (both turn with
abduction about world z), "thumb_link2" (flexes about the thumb's flexure
axis at the end of the metacarpal). :func:`body_transforms` moves each body
from the open pose (:meth:`Pose.open`) to another pose; the builders
(:mod:`handcad.parts`), the checks and the pictures all move parts by it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

from handcad.core.errors import InputError
from handcad.core.frames import frame, rot_x, translate
from handcad.design import kinematics
from handcad.design.profile import FINGERS

BODIES = ("palm", *(f"{f}_link{i}" for f in FINGERS for i in (1, 2)), "thumb_base", "thumb_link1", "thumb_link2")
CLOSING_STEPS = 11               # finger poses open -> closed (>= 10 steps) of the motion check's closing sweep
PINCH_FINGERS = ("index", "middle")   # their tips meet the thumb tip (pinch): those body pairs may touch


def allowed_touch(ba: str, bb: str) -> bool:
    """Body pairs meant to touch in motion: the thumb tip and the index / middle tips (pinch)."""
    return any({ba, bb} == {"thumb_link2", f"{f}_link2"} for f in PINCH_FINGERS)


def lerp_pose(a, b, t):
    """Linear blend of two poses of any nesting of dataclasses, dicts, tuples and numbers."""
    if is_dataclass(a) and not isinstance(a, type):
        return replace(a, **{f.name: lerp_pose(getattr(a, f.name), getattr(b, f.name), t) for f in fields(a)
                             if f.init})
    if isinstance(a, dict):
        return {k: lerp_pose(a[k], b[k], t) for k in a}
    if isinstance(a, (tuple, list)) and not isinstance(a, str):
        return type(a)(lerp_pose(x, y, t) for x, y in zip(a, b))
    if isinstance(a, (int, float, np.floating)) and not isinstance(a, bool):
        return float(a) + (float(b) - float(a)) * t
    return a


def closing_sweep(open_, closed, steps: int = CLOSING_STEPS) -> list[tuple[str, object]]:
    """The digits closing together, ``open_`` -> ``closed`` (poses) in ``steps`` poses: [(label, pose)]."""
    n = max(int(steps), 2)
    return [(f"closing {i}/{n - 1}", lerp_pose(open_, closed, i / (n - 1))) for i in range(n)]


def open_abduction(design) -> float:
    """The thumb abduction of the open pose: the middle of its range (deg)."""
    lo, hi = design.joint_ranges.thumb_abduction
    return 0.5 * (lo + hi)


def metacarpal_frame(design, abduction_deg: float) -> np.ndarray:
    """The thumb's metacarpal frame at an abduction (deg): X the flexion axis, Z along the metacarpal, Y dorsal."""
    a, t2 = math.radians(abduction_deg), math.radians(design.thumb.theta_2t)
    u = np.array([math.cos(a), math.sin(a), 0.0])
    z = np.array([0.0, 0.0, 1.0])
    Z = math.cos(t2) * u + math.sin(t2) * z
    X = np.cross(u, z)
    return frame(X, np.cross(Z, X), Z, np.zeros(3))


@dataclass
class Pose:
    fingers: dict[str, tuple[float, float]] = field(default_factory=dict)   # (q1, q2) deg
    thumb_abduction: float = -90.0
    thumb_flexion: float = 0.0

    @classmethod
    def open(cls, design) -> "Pose":
        lo = design.joint_ranges.thumb_flexion[0]
        return cls({f: (design.joint_ranges.finger_proximal[0], design.joint_ranges.finger_distal[0]) for f in FINGERS},
                   open_abduction(design), lo)

    @classmethod
    def closed(cls, design) -> "Pose":
        jr = design.joint_ranges
        return cls({f: (jr.finger_proximal[1], jr.finger_distal[1]) for f in FINGERS}, open_abduction(design),
                   jr.thumb_flexion[1])


def _rot_z(deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def _about(T_frame, z_along: float, deg: float) -> np.ndarray:
    """Rotation by deg about the frame's X axis through its point (0, 0, z_along), as a world motion."""
    local = translate((0, 0, z_along)) @ rot_x(deg) @ translate((0, 0, -z_along))
    return T_frame @ local @ np.linalg.inv(T_frame)


def body_transforms(design, pose: Pose) -> dict[str, np.ndarray]:
    """World motion of every body from the open pose to ``pose`` (identity at the open pose)."""
    op = Pose.open(design)
    out = {"palm": np.eye(4)}
    for f in FINGERS:
        q1, q2 = pose.fingers.get(f, op.fingers[f])
        for name, v, (lo, hi) in (("q1", q1, design.joint_ranges.finger_proximal), ("q2", q2, design.joint_ranges.finger_distal)):
            if not lo - 1e-9 <= v <= hi + 1e-9:
                raise InputError(f"pose.fingers.{f}.{name}", v, f"must be in {lo:g}..{hi:g} deg")
        T = kinematics.finger_base2world(design, f)
        m1 = _about(T, 0.0, q1 - op.fingers[f][0])
        out[f"{f}_link1"] = m1
        out[f"{f}_link2"] = m1 @ _about(T, design.fingers[f].l1, q2 - op.fingers[f][1])
    lo, hi = design.joint_ranges.thumb_flexion
    if not lo - 1e-9 <= pose.thumb_flexion <= hi + 1e-9:
        raise InputError("pose.thumb_flexion", pose.thumb_flexion, f"must be in {lo:g}..{hi:g} deg")
    lo, hi = design.joint_ranges.thumb_abduction
    if not lo - 1e-9 <= pose.thumb_abduction <= hi + 1e-9:
        raise InputError("pose.thumb_abduction", pose.thumb_abduction, f"must be in {lo:g}..{hi:g} deg")
    ra = _rot_z(pose.thumb_abduction - op.thumb_abduction)
    out["thumb_base"] = out["thumb_link1"] = ra
    M = metacarpal_frame(design, op.thumb_abduction)
    out["thumb_link2"] = ra @ _about(M, design.thumb.l_1t, pose.thumb_flexion - op.thumb_flexion)
    return out
