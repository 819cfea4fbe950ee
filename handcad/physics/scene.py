"""A grasp scene: the hand model with one free object (a cylinder or a box)  compiled once per shape; the object's size, mass and pose are changed in place between trials."""
from __future__ import annotations

import math

import numpy as np

from handcad.design import kinematics as K
from handcad.physics import force as F
from handcad.physics.mjcf import MM, SimModel
from handcad.physics.model import compile_model, hand_xml

OBJECT_BITS = 'contype="1" conaffinity="6"'
TABLE_BITS = 'contype="8" conaffinity="1"'     # touches the object only (the hand's geoms are (2|4, 1|5))
TABLE_HALF_MM = (300.0, 300.0, 2.0)            # the support an unassisted object stands on while the hand closes
AWAY_M = 10.0                                  # where the table waits when it is not used


def _object_xml(shape: str) -> str:
    # compiled at the largest size tested: its bounding volumes (broad and mid phase) stay conservative
    # when the trials shrink it in place
    geom = ('type="cylinder" size="0.1 0.1"' if shape == "cylinder" else 'type="box" size="0.1 0.1 0.1"')
    return (f'<body name="object" pos="0 -0.2 0.1"><freejoint name="object"/>'
            f'<geom name="object" {geom} {OBJECT_BITS} friction="0 0 0" condim="4" '
            f'solref="0.004 1" solimp="0.95 0.99 0.0005" margin="0" mass="0.05" rgba="0.2 0.6 0.9 0.6"/></body>'
            + _table_xml())


def _table_xml() -> str:
    from handcad.core import templates
    mu = float(templates.load("grasp_tests")["protocol"]["table_friction"])
    size = " ".join(f"{v * MM:g}" for v in TABLE_HALF_MM)
    return (f'<geom name="table" type="box" size="{size}" pos="{AWAY_M:g} {AWAY_M:g} {AWAY_M:g}" {TABLE_BITS} '
            f'friction="{mu:g} 0.005 0.0001" condim="4" solref="0.004 1" rgba="0.6 0.5 0.4 0.4" group="5"/>')


class Scene:
    """One compiled hand + object model (``shape``: "cylinder" or "box")."""

    def __init__(self, sm: SimModel, shape: str):
        import mujoco
        self.sm, self.shape = sm, shape
        b = sm.info["builder"]
        xml = hand_xml(b, sm.info["body_xml"], sm.info["tendon_xml"], sm.info["act_xml"], _object_xml(shape))
        self.m = compile_model(sm, xml)
        self.d = mujoco.MjData(self.m)
        self.body = self.m.body("object").id
        self.geom = self.m.geom("object").id
        self.qadr = self.m.joint("object").qposadr[0]
        self.vadr = self.m.joint("object").dofadr[0]
        self.mirror = np.diag([-1.0, 1.0, 1.0]) if sm.side == "left" else np.eye(3)
        # the table is turned at run time (place_table): MuJoCo skips a geom's own rotation when it was compiled in
        # its body's frame (geom_sameframe), and would keep the table lying in the world's x-y plane
        self.m.geom_sameframe[self.m.geom("table").id] = int(mujoco.mjtSameFrame.mjSAMEFRAME_NONE)
        # the hand's geoms by what they belong to: "palm" or a digit (g_<digit>_<link>_<piece>, g_palm_<cell>)
        self.geom_owner = {k: name.split("_")[1] for k in range(self.m.ngeom)
                           if (name := mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_GEOM, k) or "").startswith("g_")}
        self.palm_geoms = {k for k, owner in self.geom_owner.items() if owner == "palm"}

    def set_object(self, dims_mm, mass_g: float) -> None:
        """Sizes: a cylinder (diameter, length), a box (size, depth, length); mass in g (uniform solid)."""
        m, g = self.m, self.geom
        if self.shape == "cylinder":
            r, h = 0.5 * dims_mm[0] * MM, 0.5 * dims_mm[1] * MM
            m.geom_size[g] = [r, h, 0.0]
            I = np.array([(3 * r * r + 4 * h * h) / 12, (3 * r * r + 4 * h * h) / 12, r * r / 2])
        else:
            a, b, c = (0.5 * v * MM for v in dims_mm)
            m.geom_size[g] = [a, b, c]
            I = np.array([b * b + c * c, a * a + c * c, a * a + b * b]) / 3.0
        mass = mass_g * 1e-3
        m.body_mass[self.body] = mass
        m.body_inertia[self.body] = I * mass      # (mj_setConst would reset the data to qpos0: not called)

    def set_pose(self, centre_mm, R: np.ndarray) -> None:
        """Object centre (world mm, right-hand coordinates: mirrored for a left hand) and orientation (its
        local axes as the columns of R: local z = the cylinder's axis / the box's length)."""
        import mujoco
        c = self.mirror @ np.asarray(centre_mm, float) * MM
        Rm = self.mirror @ R @ self.mirror if self.sm.side == "left" else R
        if np.linalg.det(Rm) < 0:
            Rm = Rm @ np.diag([-1.0, 1.0, 1.0])
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, Rm.ravel())
        self.d.qpos[self.qadr:self.qadr + 3] = c
        self.d.qpos[self.qadr + 3:self.qadr + 7] = q
        self.d.qvel[self.vadr:self.vadr + 6] = 0.0

    def support_extent(self, direction) -> float:
        """How far (m) the object reaches from its centre along a unit direction (world)."""
        u = np.asarray(direction, float) / np.linalg.norm(direction)
        R = self.d.xmat[self.body].reshape(3, 3)
        half = self.m.geom_size[self.geom]
        local = R.T @ u
        if self.shape == "cylinder":
            return float(half[1] * abs(local[2]) + half[0] * math.hypot(local[0], local[1]))
        return float(np.abs(local) @ half)

    def place_table(self, gravity_dir) -> None:
        """The table under the object (its top face touching the object's lowest point along gravity), square
        to gravity (runs mj_forward)."""
        import mujoco
        g = np.asarray(gravity_dir, float) / np.linalg.norm(gravity_dir)
        mujoco.mj_forward(self.m, self.d)
        k = self.m.geom("table").id
        c = self.d.xpos[self.body] + g * (self.support_extent(g) + TABLE_HALF_MM[2] * MM)
        z = -g
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, np.column_stack([x, np.cross(z, x), z]).ravel())
        self.m.geom_pos[k], self.m.geom_quat[k] = c, q
        mujoco.mj_forward(self.m, self.d)

    def remove_table(self) -> None:
        k = self.m.geom("table").id
        self.m.geom_pos[k] = [AWAY_M] * 3

    def object_pos(self) -> np.ndarray:
        return self.d.xpos[self.body].copy()

    def contacts(self, margin_m: float = 0.0) -> list:
        """The object's contacts with the hand, reported up to ``margin_m`` apart (runs mj_forward): (distance m,
        negative = penetration; unit normal from the hand to the object; the hand geom's id)."""
        import mujoco
        self.m.geom_margin[self.geom] = margin_m
        try:
            mujoco.mj_forward(self.m, self.d)
            out = []
            for k in range(self.d.ncon):
                c = self.d.contact[k]
                if self.geom in (c.geom1, c.geom2):
                    sign, other = (1.0, c.geom1) if c.geom2 == self.geom else (-1.0, c.geom2)
                    out.append((float(c.dist), sign * np.array(c.frame[:3]), int(other)))
        finally:
            self.m.geom_margin[self.geom] = 0.0
        return out

    def touching(self) -> list[str]:
        """What of the hand touches the object now ("palm" and digit names, sorted): the contacts of the last
        step, read as they are (no mj_forward: reading them does not change the run)."""
        owners = set()
        for k in range(self.d.ncon):
            c = self.d.contact[k]
            if self.geom in (c.geom1, c.geom2):
                owner = self.geom_owner.get(int(c.geom1 if c.geom2 == self.geom else c.geom2))
                if owner is not None:
                    owners.add(owner)
        return sorted(owners)

    def hand_contacts(self, margin_m: float = 0.0) -> float:
        """Least distance (m) from the object to the hand (negative: penetration), over current contacts."""
        return min((dist for dist, _, _ in self.contacts(margin_m)), default=math.inf)


def placement(hand, obj: dict, size_mm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre mm, orientation R, squeeze direction n) of an object: midway between the thumb's tip and
    the grasp's fingertips where the force model has them meet it; its size along the squeeze line, a
    cylinder's or box's axis across the hand (power) or square to it (precision)."""
    paths = {dg: F.free_path(hand, hand.digits[dg], n=31) for dg in hand.digits}
    abd = F.preset_abduction(hand, obj["grasp"])
    fingers = [f for f in obj["digits"] if f != "thumb"] or ["index"]
    pts_f, pts_t = [], []
    for f in fingers[:2]:
        c = F.contact_closure(hand, paths, f, size_mm, abd) or (0.0, 0.0)
        qf, qt = np.degrees(F.pose_at(paths[f], c[0])), np.degrees(F.pose_at(paths["thumb"], c[1]))
        pts_f.append(K.finger_points(hand.design, f, qf[0], qf[1])[-1])
        pts_t.append(K.thumb_points(hand.design, abd, qt[0])[-1])
    pf, pt = np.mean(pts_f, axis=0), np.mean(pts_t, axis=0)
    n = pf - pt
    n = n / (np.linalg.norm(n) or 1.0)
    centre = 0.5 * (pf + pt)
    if F.GRASP_KIND[obj["grasp"]] == "power":
        axis = np.array([1.0, 0.0, 0.0])
        bases = K.finger_bases(hand.design)
        centre[0] = float(np.mean([bases[f][0] for f in ("index", "middle", "ring", "pinky")]))
    else:
        axis = np.cross(n, [1.0, 0.0, 0.0])
        axis = axis / (np.linalg.norm(axis) or 1.0)
    n = n - (n @ axis) * axis
    n = n / np.linalg.norm(n)
    R = np.column_stack([n, np.cross(axis, n), axis])     # local x: the squeeze (the box's size), z: the axis
    return centre, R, n


LATERAL_STEP_DEG = 1.0      # the thumb's flexion scan in lateral_gap
LATERAL_REACH_MM = 50.0     # distances beyond this are reported as this


def lateral_gap(scene, obj: dict) -> dict:
    """How close the thumb comes to the curled finger of a lateral (key) grasp: the finger (the grasp's first,
    else the index) at the preset's share, the thumb at its abduction flexing over its range in LATERAL_STEP_DEG
    steps; the least distance between the hulls of its links and the finger's (mm, negative: the thumb's path runs
    into the finger, which then stops it). A card thinner than a positive gap is never squeezed between them."""
    import mujoco

    from handcad.core import templates
    from handcad.physics.trials import abduction_qpos, digit_share
    m, hand = scene.m, scene.sm.hand
    finger = next((f for f in obj["digits"] if f != "thumb"), "index")
    share = digit_share(templates.load("grasps")["preset"][obj["grasp"]], obj["digits"], finger)
    d = mujoco.MjData(m)
    d.qpos[m.joint("thumb_abduction").qposadr[0]] = abduction_qpos(hand, obj["grasp"])   # as the trial's driver
    for name, v in zip((f"{finger}_base", f"{finger}_distal"), F.pose_at(F.free_path(hand, hand.digits[finger]), share)):
        d.qpos[m.joint(name).qposadr[0]] = v      # the finger where its free path (PRB statics) puts it at that share
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, k) or "" for k in range(m.ngeom)]
    thumb = [k for k, nm in enumerate(names) if nm.startswith("g_thumb_link")]
    other = [k for k, nm in enumerate(names) if nm.startswith(f"g_{finger}_link")]
    j = m.joint("thumb_flexion")
    lo, hi = (m.jnt_range[j.id] if m.jnt_limited[j.id] else (0.0, math.pi / 2))
    reach, ft = LATERAL_REACH_MM * MM, np.zeros(6)
    best = (reach, lo)
    for q in np.arange(lo, hi + 1e-9, math.radians(LATERAL_STEP_DEG)):
        d.qpos[j.qposadr[0]] = q
        mujoco.mj_kinematics(m, d)
        for a in thumb:
            for b in other:
                dist = mujoco.mj_geomDistance(m, d, a, b, reach, ft)
                if dist < best[0]:
                    best = (dist, q)
    return {"finger": finger, "finger_share": share, "least_gap_mm": round(best[0] / MM, 3),
            "at_thumb_flexion_deg": round(math.degrees(best[1]), 1)}
