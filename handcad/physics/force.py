"""The force model: servo -> tendon -> joint torques -> fingertip and grip forces -> holding weights.

Per digit (a chain of PRB flexure joints j with cable moment arm r_j and stiffness K_j):

* tendon tension at the servo's stall ``T0 = tau_stall(V) / R_pulley``; the ring and pinky share their
  servo's tension (one rigid pulley or the floating equaliser pulley: ``T0 / 2`` each when both press);
* capstan loss along the route: at joint j the tension is ``T0 exp(-mu_c w_j)``, w_j the palm route's
  turning angle plus the angles of the joints crossed before j (the cable turns with each flexure);
* joint torque ``tau_j = T_j r_j - K_j q_j`` (the flexure's return torque at its flexion q_j);
* free closing: each joint flexes until ``T_j r_j = K_j q_j`` (or its stop): the path q(s) over the
  servo's share s of the full excursion sum(r_j q_max,j);
* forces at the pads: a tip (precision) contact on the last segment, normal to it, at the pad centre
  half a digit thickness short of the tip: ``F_tip = tau_last / lever``; a power contact at mid-link on
  both links: ``F2 = tau_2 / (l2 / 2)``, ``F1 = (tau_1 - F2 (l1 cos q2 + l2 / 2)) / (l1 / 2)``, F1 >= 0;
* holding an object of Table IV by friction (gravity along the object, the pads' mu): the object is
  squeezed between its active digits and, in a power grasp, the palm, which returns their total:
  ``sum N = 2 sum N_active``; between digits only (pinch, tripod) the weaker side sets the squeeze,
  ``sum N = 2 min(N_thumb, sum N_fingers)``; a lateral (key) pinch presses the card with the thumb pad
  against the curled index, ``sum N = 2 N_thumb``. ``W = mu sum N / g``.

Where a digit meets an object: on the free path, at the closure where the kinematic gap between its tip
and the thumb's tip (the thumb at the grasp preset's abduction, both pads' half thickness off) equals
the object's size.
"""
from __future__ import annotations

import math

import numpy as np

from handcad.check.limits import BASE_FIRST_FRACTION, DISTAL_LATER_FRACTION
from handcad.core import templates
from handcad.design import kinematics as K
from handcad.physics.figures import Digit, Hand, digit_wrap_rad, tension_n

G = 9.80665
GRASP_KIND = {"large_diameter": "power", "small_diameter": "power", "medium_wrap": "power",
              "pinch": "precision", "writing_tripod": "precision", "lateral": "lateral"}
PATH_SAMPLES = 46


def stall_tension(hand: Hand, digit: str, shared: bool = True) -> float:
    """Tension (N) the digit's cable carries at its servo's stall (ring and pinky: half, when shared)."""
    T = tension_n(hand, hand.digits[digit].servo)
    return 0.5 * T if shared and digit in ("ring", "pinky") else T


def capstan(hand: Hand, d: Digit, q_rad) -> np.ndarray:
    """Tension factor at each joint: exp(-mu (palm route wrap and way in + joints crossed before it))."""
    q = np.asarray(q_rad, float)
    w0 = digit_wrap_rad(d)
    before = np.concatenate([[0.0], np.cumsum(q)[:-1]])
    return np.exp(-hand.cable_mu * (w0 + before))


def joint_torques(hand: Hand, d: Digit, q_rad, tension_n: float) -> np.ndarray:
    """tau_j = T_j r_j - K_j q_j (N*mm) at flexions q (rad) and servo-side tension T (N)."""
    q = np.asarray(q_rad, float)
    r = np.array([j.moment_arm_mm for j in d.joints])
    k = np.array([j.stiffness_nmm for j in d.joints])
    return tension_n * capstan(hand, d, q) * r - k * q


def free_pose(hand: Hand, d: Digit, tension_n: float) -> np.ndarray:
    """Equilibrium flexions (rad) of a digit closing freely under a tension: T_j r_j = K_j q_j, at the stops."""
    r = np.array([j.moment_arm_mm for j in d.joints])
    k = np.array([j.stiffness_nmm for j in d.joints])
    hi = np.radians([j.range_deg[1] for j in d.joints])
    lo = np.radians([j.range_deg[0] for j in d.joints])
    q = np.zeros(len(d.joints))
    for _ in range(12):                      # the capstan factor depends on q: a few fixed-point steps
        q = np.clip(tension_n * capstan(hand, d, q) * r / k, lo, hi)
    return q


def free_path(hand: Hand, d: Digit, n: int = PATH_SAMPLES) -> dict:
    """The free closing path over the servo share s = excursion / full excursion: s, q (rad), tension (N)."""
    r = np.array([j.moment_arm_mm for j in d.joints])
    hi = np.radians([j.range_deg[1] for j in d.joints])
    e_max = float(r @ hi)
    t_full = float(max(j.stiffness_nmm * h / (j.moment_arm_mm * math.exp(-hand.cable_mu * 12.0))
                       for j, h in zip(d.joints, hi)))
    tens = np.concatenate([[0.0], np.geomspace(1e-4, t_full, 400)])
    qs = np.array([free_pose(hand, d, t) for t in tens])
    e = qs @ r / e_max
    keep = np.concatenate([[True], np.diff(e) > 1e-12])      # strictly increasing for the interpolation
    e, qs, tens = e[keep], qs[keep], tens[keep]
    s = np.linspace(0.0, 1.0, n)
    q_out = np.stack([np.interp(s, e, qs[:, k]) for k in range(qs.shape[1])], axis=1)
    return {"s": s, "q": q_out, "tension_n": np.interp(s, e, tens), "excursion_mm": e_max}


def pose_at(path: dict, s: float) -> np.ndarray:
    return np.array([np.interp(s, path["s"], path["q"][:, k]) for k in range(path["q"].shape[1])])


def tip_lever_mm(d: Digit) -> float:
    """Moment arm about the last joint of a pad force normal to the last segment, at the tip pad."""
    pad = d.links_mm[-1] - 0.5 * d.thickness_mm
    if len(d.links_mm) == 1:
        return pad
    return d.links_mm[0] * math.cos(math.radians(d.bend_deg)) + pad


def tip_force_n(hand: Hand, d: Digit, q_rad, tension: float) -> float:
    """Normal force at the tip pad (N) of a digit held at q, pulled with ``tension`` at its servo."""
    return max(0.0, float(joint_torques(hand, d, q_rad, tension)[-1]) / tip_lever_mm(d))


def power_forces_n(hand: Hand, d: Digit, q_rad, tension: float) -> tuple[float, float]:
    """(proximal, distal) mid-link normal forces (N) of a finger wrapped on an object at q (power grasp)."""
    tau = joint_torques(hand, d, q_rad, tension)
    if len(d.joints) == 1:                   # the thumb: one link pressing at its middle
        lever = 0.5 * (d.links_mm[0] + d.links_mm[-1])
        return 0.0, max(0.0, float(tau[0]) / lever)
    l1 = d.joints[1].z_mm - d.joints[0].z_mm
    l2 = d.links_mm[-1]
    f2 = max(0.0, float(tau[1]) / (0.5 * l2))
    f1 = (float(tau[0]) - f2 * (l1 * math.cos(float(q_rad[1])) + 0.5 * l2)) / (0.5 * l1)
    return max(0.0, f1), f2


def flexion_order(hand: Hand, d: Digit) -> dict:
    """Closing freely: the tension at which the proximal joint reaches half its range and the distal a
    tenth (the paper's Fig. 7e: the proximal first)."""
    if len(d.joints) < 2:
        return {"applies": False}

    def tension_when(k, frac):
        lo_t, hi_t = 0.0, 1e4
        target = math.radians(d.joints[k].range_deg[0] + frac * (d.joints[k].range_deg[1] - d.joints[k].range_deg[0]))
        for _ in range(60):
            mid = 0.5 * (lo_t + hi_t)
            lo_t, hi_t = (mid, hi_t) if free_pose(hand, d, mid)[k] < target else (lo_t, mid)
        return hi_t
    t1, t2 = tension_when(0, BASE_FIRST_FRACTION), tension_when(1, DISTAL_LATER_FRACTION)
    return {"applies": True, "tension_proximal_half_n": t1, "tension_distal_tenth_n": t2, "proximal_first": t1 < t2,
            "stiffness_ratio_base_over_distal": d.joints[0].stiffness_nmm / d.joints[1].stiffness_nmm}


def preset_abduction(hand: Hand, grasp: str) -> float:
    """Thumb abduction (deg) of a grasps.toml preset: 0 = the range's top, 1 = its bottom."""
    lo, hi = hand.design.joint_ranges.thumb_abduction
    frac = float(templates.load("grasps")["preset"][grasp]["thumb_abduction"])
    return hi - frac * (hi - lo)


def _tips(hand, digit, path, abd):
    q = np.degrees(path["q"])
    if digit == "thumb":
        return K.thumb_points(hand.design, abd, q[:, 0])[:, -1]
    return K.finger_points(hand.design, digit, q[:, 0], q[:, 1])[:, -1]


def contact_closure(hand: Hand, paths: dict, finger: str, size_mm: float, abd: float):
    """(finger s, thumb s) on their free paths where the finger's and the thumb's tip pads are ``size_mm``
    apart, the least closure of the two that gets there (else the pair that comes closest); None when the
    open hand is already narrower than the object."""
    d_f, d_t = hand.digits[finger], hand.digits["thumb"]
    pads = 0.5 * (d_f.thickness_mm + d_t.thickness_mm)
    tf, tt = _tips(hand, finger, paths[finger], abd), _tips(hand, "thumb", paths["thumb"], abd)
    gap = np.linalg.norm(tf[:, None, :] - tt[None, :, :], axis=-1) - pads      # (s_f, s_t)
    if gap[0, 0] < size_mm:
        return None
    sf, st = np.meshgrid(paths[finger]["s"], paths["thumb"]["s"], indexing="ij")
    miss = np.abs(gap - size_mm)
    score = np.where(gap <= size_mm + 1.0, sf + st, 10.0 + miss)
    k = np.unravel_index(int(np.argmin(score)), score.shape)
    return float(sf[k]), float(st[k])
