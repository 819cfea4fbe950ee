"""Parts at a pose: poses blended and edited (finger, thumb), the rigid parts' manifolds moved by the
bodies' transforms (cached), and one body's parts as one manifold."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from handcad.check.geometry import aabb
from handcad.check.model import Model
from handcad.core.errors import HandcadError
from handcad.core.mesh import matrix3x4


def thumb_pose(pose, abduction, flexion):
    """``pose`` (a poses.Pose) with the thumb at (abduction, flexion) degrees."""
    return replace(pose, thumb_abduction=float(abduction), thumb_flexion=float(flexion))


def finger_pose(pose, finger, q1, q2):
    """``pose`` (a poses.Pose) with one finger at flexions (q1, q2) degrees."""
    if finger not in pose.fingers:
        raise HandcadError(f"Pose: no finger {finger!r}")
    return replace(pose, fingers={**pose.fingers, finger: (float(q1), float(q2))})


class Posed:
    """Parts moved to one pose: transformed manifolds and their AABBs, cached per body transform."""

    def __init__(self, model: Model, rigid: list):
        self.model, self.rigid = model, rigid
        self._cache = {}

    def at(self, T_by_body: dict):
        out = {}
        for n in self.rigid:
            g = self.model.parts[n]
            T = np.asarray(T_by_body.get(g.body, np.eye(4)), dtype=float)
            key = (n, np.round(T, 6).tobytes())
            if key not in self._cache:
                m = g.manifold if np.allclose(T, np.eye(4)) else g.manifold.transform(matrix3x4(T))
                self._cache[key] = (m, aabb(m))
            out[n] = self._cache[key]
        return out


def body_manifold(model, at, body):
    import manifold3d
    ms = [at[p][0] for p in at if model.parts[p].body == body]
    if not ms:
        return None
    return manifold3d.Manifold.batch_boolean(ms, manifold3d.OpType.Add) if len(ms) > 1 else ms[0]
