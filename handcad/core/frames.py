"""Rigid 4x4 transforms as numpy arrays (no CAD kernel): rotations, translations, frames from their axes."""
from __future__ import annotations

import math

import numpy as np


def rot_x(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def translate(v) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = v
    return T


def frame(X, Y, Z, origin) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = X, Y, Z, origin
    return T


# --- left and right hands ----------------------------------------------------
# handcad computes every hand as a right hand: the design, the parts' meta, the poses and the checks are in
# the right hand's frame. A left hand is its mirror image x -> -x (the palm's lateral axis), applied once, at
# the file edge: the export writes the mirrored meshes and solids, and the readers (the checks, the
# simulation) mirror the files back. Mirroring is exact (a sign), so the checks measure the files' geometry.

SIDES = ("right", "left")
MIRROR_X = np.diag([-1.0, 1.0, 1.0, 1.0])


def side_matrix(side: str) -> np.ndarray:
    """The 4x4 reflection from the right hand's frame to ``side``'s (the identity for a right hand)."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, not {side!r}")
    return MIRROR_X.copy() if side == "left" else np.eye(4)


def sided(T, side: str) -> np.ndarray:
    """A rigid motion ``T`` of the right hand's frame as the same motion of ``side``'s mirrored frame:
    S T S (still a rotation + translation; the identity conjugation for a right hand)."""
    S = side_matrix(side)
    return S @ np.asarray(T, dtype=float) @ S
