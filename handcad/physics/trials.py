"""One grasp trial in a :class:`handcad.physics.scene.Scene`: the hand closes on the object (held still by
its pose put back every step when assisted, free when not; no gravity), the object is let go, gravity comes on, and it is held
when it stays within the protocol's tolerance of where gravity found it for the hold time.

Servos move as the Maestro moves them (:mod:`handcad.control.motion`): at most their speed (the datasheet's at
the supply voltage, and the calibration's commanded speed limit), ramping up and down at the calibration's
acceleration limit. The grasp's digits are commanded to their calibrated closed end (a position servo
squeezing what it meets), the others to the grasps.toml preset's share. The sequencing is the paper's
(Sec. IV.C) and the servo driver's: the thumb is placed first, at its preset's share, and the fingers close
``thumb_lead_s`` later (grasps.toml); the thumb, when it is one of the grasp's digits, closes on onto the object
with them. (Before, the thumb closed all the way alone for 0.5 s, and knocked every free-standing cylinder from
60 mm up off the table before the fingers came.)
The hand closes for the protocol's ``close_s`` or until the slowest move has ended, whichever is later.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from handcad.control import motion as MOTION
from handcad.core import templates
from handcad.physics.force import GRASP_KIND, preset_abduction
from handcad.physics.mjcf import MM

class Diverged(RuntimeError):
    """MuJoCo found NaN, Inf or huge values and reset the state: the trial's result means nothing."""


def step(m, d) -> None:
    """One ``mj_step``; :class:`Diverged` if MuJoCo had to reset the state (NaN, Inf or huge values: it then
    carries on from the initial state, which a trial would read as a result). A reset puts the clock back to
    one time step, so the clock not advancing is the sign (one float read: the step loop is the hot path)."""
    import mujoco
    t = d.time
    mujoco.mj_step(m, d)
    if d.time <= t:
        raise Diverged(f"the simulation diverged at t = {t:.3f} s (MuJoCo reset its state)")


class Warnings:
    """MuJoCo's warnings collected instead of printed and appended to MUJOCO_LOG.TXT in the working folder:
    ``with Warnings() as w: ...``; ``w.counts`` is {message without its time: count}."""

    def __init__(self):
        self.counts: dict[str, int] = {}

    def _note(self, msg: str) -> None:
        key = msg.split(" Time = ")[0].strip()
        self.counts[key] = self.counts.get(key, 0) + 1

    def __enter__(self):
        import mujoco
        self._prev = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self._note)
        return self

    def __exit__(self, *exc):
        import mujoco
        mujoco.set_mju_user_warning(self._prev)
        return False


SERVO_DIGITS = {"index": ("index",), "middle": ("middle",), "ring_pinky": ("ring", "pinky"),
                "thumb_flexion": ("thumb",)}


def servo_share(preset: dict, digits, servo: str) -> float:
    """The share of its excursion a trial commands a servo to: 1 when it moves one of the grasp's digits, else
    the grasps.toml preset's."""
    return 1.0 if any(dg in digits for dg in SERVO_DIGITS[servo]) else float(preset[servo])


def digit_share(preset: dict, digits, digit: str) -> float:
    """:func:`servo_share` of the servo that moves ``digit``."""
    return servo_share(preset, digits, next(k for k, dgs in SERVO_DIGITS.items() if digit in dgs))


def abduction_qpos(hand, grasp: str) -> float:
    """The thumb abduction joint's position (rad; its zero is the middle of the range) at a grasps.toml preset."""
    lo, hi = hand.design.joint_ranges.thumb_abduction
    return math.radians(preset_abduction(hand, grasp) - 0.5 * (lo + hi))


class Driver:
    """The servo commands of one grasp over time: actuator controls from servo shares."""

    def __init__(self, scene, grasp: str, digits, proto: dict | None = None):
        """``proto``: a protocol whose ``thumb_lead_s`` (if it has one) replaces grasps.toml's."""
        import mujoco
        sm, m = scene.sm, scene.m
        self.scene = scene
        preset = templates.load("grasps")["preset"][grasp]
        timing = templates.load("grasps")["timing"]
        cap = float(templates.load("controller")["motion"]["max_speed_deg_s"])
        d0 = mujoco.MjData(m)
        mujoco.mj_forward(m, d0)
        cal = (sm.info.get("calibration") or {}).get("servos", {})
        lead = float((proto or {}).get("thumb_lead_s", timing["thumb_lead_s"]))
        # per actuator: (id, open length, excursion m, stages); a stage: (start s, from share, to share, turn deg,
        # deg/s, deg/s^2), in order, each starting when the one before has ended
        self.rows, ends = [], [0.0]
        for servo, acts in sm.actuators.items():
            if servo == "thumb_abduction":
                continue
            share = servo_share(preset, digits, servo)
            exc = float(cal[servo]["excursion_mm"]) * MM if servo in cal else None
            turn = math.degrees(exc / (sm.hand.pulley_radius_mm[servo] * MM)) if exc else 60.0
            c = cal.get(servo) or {}
            pulses = (c.get("pulse_min_us"), c.get("pulse_max_us"), c.get("travel_deg"))
            limit = MOTION.speed_deg_s(c.get("speed_limit", 0), *pulses) if all(pulses) else None
            speed = min(sm.hand.servos[servo].speed_deg_s, cap, limit or cap)
            accel = MOTION.accel_deg_s2(c.get("accel_limit", 0), *pulses) if all(pulses) else None
            if servo != "thumb_flexion":
                targets = [(lead, share)]
            else:                                   # placed at its preset first; on with the fingers if it squeezes
                placed = min(float(preset[servo]), share)
                targets = [(0.0, placed)] + ([(lead, share)] if share > placed else [])
            stages, t, at = [], 0.0, 0.0
            for start, to in targets:
                start = max(start, t)
                stages.append((start, at, to, abs(to - at) * turn, speed, accel))
                t, at = start + MOTION.move_time_s(abs(to - at) * turn, speed, accel), to
            ends.append(t)                          # the last stage's end
            for a in acts:
                k = m.actuator(a["actuator"]).id
                self.rows.append((k, float(d0.actuator_length[k]), exc, tuple(stages)))
        self.end_s = max(ends)
        self.abduction = abduction_qpos(sm.hand, grasp)
        self.ab_act = m.actuator("a_thumb_abduction").id
        self.power = GRASP_KIND.get(grasp) == "power"
        self.ab_q = m.joint("thumb_abduction").qposadr[0]

    def start(self, d) -> None:
        d.qpos[self.ab_q] = self.abduction
        d.ctrl[self.ab_act] = self.abduction
        for k, L0, *_ in self.rows:
            d.ctrl[k] = L0

    def share_at(self, stages, t: float) -> float:
        """The share of its excursion a servo is at, t s after the close began."""
        at = 0.0
        for start, a, b, turn, speed, accel in stages:
            if t < start:
                break
            at = a + MOTION.fraction_done(turn, speed, accel, t - start) * (b - a)
        return at

    def apply(self, d, t: float) -> None:
        for k, L0, exc, stages in self.rows:
            d.ctrl[k] = L0 - self.share_at(stages, t) * exc


def run_until(scene, driver, t_end: float, pin=None) -> None:
    """Step to t_end; ``pin``: the object's (qpos, ) held still there (assisted)."""
    m, d = scene.m, scene.d
    q, v = scene.qadr, scene.vadr
    while d.time < t_end:
        driver.apply(d, d.time)
        step(m, d)
        if pin is not None:
            d.qpos[q:q + 7] = pin
            d.qvel[v:v + 6] = 0.0


def close(scene, driver, assisted: bool, proto: dict, gravity_dir=None) -> None:
    """Reset the hand to its open pose with the object where it was set, and close the hand on it: held still
    when assisted; else standing on a table under gravity (``gravity_dir``), as an object the hand picks up,
    and the table taken away when the hand has closed (without ``gravity_dir``: floating free)."""
    import mujoco
    m, d = scene.m, scene.d
    obj = d.qpos[scene.qadr:scene.qadr + 7].copy()
    mujoco.mj_resetData(m, d)
    d.qpos[scene.qadr:scene.qadr + 7] = obj
    m.opt.gravity[:] = 0.0
    scene.remove_table()
    driver.start(d)
    mujoco.mj_forward(m, d)
    if driver.power:
        seat_on_palm(scene, float(proto["clearance_mm"]))
    obj = clear_start(scene, float(proto["clearance_mm"]))
    table = not assisted and gravity_dir is not None
    if table:
        scene.place_table(gravity_dir)
        g = np.asarray(gravity_dir, float)
        m.opt.gravity[:] = 9.80665 * g / np.linalg.norm(g)
    try:
        run_until(scene, driver, max(float(proto["close_s"]), driver.end_s), obj if assisted else None)
    finally:
        if table:
            scene.remove_table()
            m.opt.gravity[:] = 0.0


def seat_on_palm(scene, clearance_mm: float, reach_mm: float = 150.0) -> None:
    """A power grasp's object is held against the palm (the paper's assisted grasps): move it along the palm's
    normal (+y, towards the palm) until its nearest palm hull is ``clearance_mm`` away. Where the digits meet
    it, with the palm far behind, the closing fingers squeeze it out as soon as it is let go."""
    import mujoco
    gaps = [dist for dist, _, other in scene.contacts(reach_mm * MM) if other in scene.palm_geoms]
    if gaps and min(gaps) > clearance_mm * MM:
        scene.d.qpos[scene.qadr + 1] += min(gaps) - clearance_mm * MM
        mujoco.mj_forward(scene.m, scene.d)


def clear_start(scene, clearance_mm: float, rounds: int = 12):
    """Move the object out of the hand's start pose (open, thumb at its preset abduction) until every hull is
    at least ``clearance_mm`` from it: each round along the contact normal of the deepest contact, by what it
    lacks. The placement puts the object where the closed digits meet it, which in the open pose can be inside
    a finger's hull (10 mm for the 128 mm cylinder); MuJoCo then pushes it out at once and it flies off when
    let go. The object's (qpos) at the end."""
    import mujoco
    q, want = scene.qadr, clearance_mm * MM
    for _ in range(rounds):
        # contacts up to a little beyond the clearance; the deepest one short of it
        short = [(dist, normal) for dist, normal, _ in scene.contacts((clearance_mm + 1.0) * MM) if dist < want]
        if not short:
            break
        dist, normal = min(short, key=lambda c: c[0])
        scene.d.qpos[q:q + 3] += normal * (want - dist + 0.05 * MM)
    mujoco.mj_forward(scene.m, scene.d)
    return scene.d.qpos[q:q + 7].copy()


class Hold(NamedTuple):
    """One hold's result. ``held``: the object stayed within the tolerance of where gravity found it for the
    hold time; ``moved_mm``: its largest displacement from there. ``settle_mm``: how far it had moved while let
    go without gravity (from where the hand closed on it to where gravity found it): an object the closed hand
    does not squeeze between opposing digits moves there until it is wedged, so a large figure says the grasp
    held it somewhere other than where it closed; ``touching``: what of the hand touched it when gravity came on
    (:meth:`Scene.touching`)."""
    held: bool
    moved_mm: float
    settle_mm: float
    touching: list


def hold(scene, driver, gravity_dir, proto: dict) -> Hold:
    """Let go, settle, gravity on, hold."""
    m, d = scene.m, scene.d
    t0 = d.time
    p_let = scene.object_pos()
    run_until(scene, driver, t0 + float(proto["settle_s"]))
    g = np.asarray(gravity_dir, float)
    m.opt.gravity[:] = 9.80665 * g / np.linalg.norm(g)
    p0 = scene.object_pos()
    settle, touching = float(np.linalg.norm(p0 - p_let)) / MM, scene.touching()
    worst, tol = 0.0, float(proto["tolerance_mm"]) * MM
    t1 = d.time + float(proto["hold_s"])
    while d.time < t1:
        driver.apply(d, d.time)
        step(m, d)
        worst = max(worst, float(np.linalg.norm(scene.object_pos() - p0)))
        if worst > tol:
            break
    m.opt.gravity[:] = 0.0
    return Hold(worst <= tol, worst / MM, settle, touching)


def get_state(scene):
    import mujoco
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    s = np.empty(mujoco.mj_stateSize(scene.m, spec))
    mujoco.mj_getState(scene.m, scene.d, s, spec)
    return s


def set_state(scene, state) -> None:
    import mujoco
    mujoco.mj_setState(scene.m, scene.d, state, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(scene.m, scene.d)
