"""The per-user MuJoCo model (``sim/hand.xml`` and ``sim/meshes/``) built from an export folder.

Bodies are the part set's own bodies (:data:`handcad.design.poses.BODIES`), their parts' STLs placed back
in the world by the manifest's print transforms, cut into convex collision pieces
(:mod:`handcad.physics.meshes`). One hinge per flexure joint on its PRB pivot, with the modelled stiffness
(:func:`handcad.design.flexure.joint_stiffness`), damping ``K x flexure_damping_s`` and its spring at rest
at the open pose; the thumb's abduction hinge on the world z axis. Spatial tendons through the routed
cable path (:mod:`handcad.physics.tendons`), the ring + pinky equaliser as one line over a floating pulley
(two branches, actuator gear 1/2) where the record has one. Position actuators for the servos: on the
tendon, pulling only, force limit stall torque / pulley radius less the palm route's capstan loss, full
force at ``servo_error_deg`` of horn; the abduction servo on its hinge, limited to its stall torque.

Units in the model: m, kg, s, N (the folder's mm x 1e-3). A left hand (``side="left"``) is the mirror
image x -> -x: positions and meshes mirrored, hinge axes as -S a, so that positive angles flex alike.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

import numpy as np

from handcad.core import templates
from handcad.physics import meshes as MS
from handcad.physics.figures import Hand, digit_wrap_rad, route_wrap_rad
from handcad.physics.tendons import split_equaliser

MM = 1e-3
S = np.diag([-1.0, 1.0, 1.0])
CONTACT = 'condim="4" solref="0.004 1" solimp="0.95 0.99 0.0005"'
BITS = {"palm": (2, 1), "finger": (2, 5), "thumb": (4, 1)}       # contype, conaffinity; objects are (1, 6)


@dataclass
class SimModel:
    xml: str                       # the hand alone (sim/hand.xml)
    assets: dict                   # mesh file name -> bytes
    side: str
    hand: Hand
    actuators: dict                # servo -> [(actuator name, tendon or joint, open length m, excursion m)]
    joints: dict                   # joint name -> (digit, "base"|"distal"|"flexion"|"abduction", range rad)
    info: dict = field(default_factory=dict)


def _fmt(v) -> str:
    return " ".join(f"{float(x):.7g}" for x in np.ravel(v))


def _body_origins(hand: Hand) -> dict:
    """World origin (mm, right hand) of every simulated body: the pivot it turns about."""
    out = {"palm": np.zeros(3), "thumb_base": np.zeros(3), "thumb_link1": np.zeros(3)}
    for f, d in hand.digits.items():
        if f == "thumb":
            j = d.joints[0]
            out["thumb_link2"] = (d.frame @ np.array([0, j.pivot_y_mm, j.z_mm, 1.0]))[:3]
            continue
        for k, j in enumerate(d.joints):
            out[f"{f}_link{k + 1}"] = (d.frame @ np.array([0, j.pivot_y_mm, j.z_mm, 1.0]))[:3]
    return out


PARENT = {"thumb_base": "palm", "thumb_link1": "thumb_base", "thumb_link2": "thumb_link1"}


def _parent(body: str) -> str:
    if body in PARENT:
        return PARENT[body]
    f, link = body.rsplit("_", 1)
    return "palm" if link == "link1" else f"{f}_link1"


class _Builder:
    def __init__(self, hand: Hand, side: str):
        self.hand, self.side = hand, side
        self.m = S if side == "left" else np.eye(3)
        self.origins = {b: self.m @ p for b, p in _body_origins(hand).items()}
        self.items = {b: [] for b in self.origins}
        self.assets, self.mesh_xml = {}, []
        self.proto = templates.load("grasp_tests")["protocol"]

    def rel(self, body, p_world_mm) -> np.ndarray:
        return (self.m @ np.asarray(p_world_mm, float) - self.origins[body]) * MM

    def axis(self, a) -> np.ndarray:
        a = np.asarray(a, float)
        return -(S @ a) if self.side == "left" else a

    def add_mesh_geoms(self, pieces, inertials):
        for body, ms in sorted(pieces.items()):
            kind = "palm" if body == "palm" else "thumb" if body.startswith("thumb") else "finger"
            ct, ca = BITS[kind]
            mu = self._mu(body)
            for k, m in enumerate(ms):
                mesh = MS.mirrored(m) if self.side == "left" else m.copy()
                mesh.vertices = np.asarray(mesh.vertices) - self.origins[body]
                name = f"{body}_{k}"
                buf = io.BytesIO()
                mesh.export(buf, file_type="stl")
                self.assets[f"{name}.stl"] = buf.getvalue()
                self.mesh_xml.append(f'<mesh name="{name}" file="{name}.stl" scale="{MM} {MM} {MM}"/>')
                self.items[body].append(f'<geom name="g_{name}" type="mesh" mesh="{name}" contype="{ct}" '
                                        f'conaffinity="{ca}" friction="{mu:g} 0.001 0.0001" density="0" {CONTACT} '
                                        f'group="{1 if kind == "palm" else 2}"/>')
        for body, (mass, com, inertia) in inertials.items():
            if body not in self.items:
                continue
            c = self.rel(body, com)
            I = (self.m @ inertia @ self.m) * 1e-9
            full = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
            self.items[body].insert(0, f'<inertial pos="{_fmt(c)}" mass="{mass * 1e-3:.7g}" fullinertia="{_fmt(full)}"/>')

    def _mu(self, body) -> float:
        if body == "palm":
            return float(templates.load("materials")["pla"]["friction_coefficient"])
        d = body.split("_")[0]
        return self.hand.digits[d].pad_mu

    def joints(self) -> dict:
        out, damp_s = {}, float(self.proto["flexure_damping_s"])
        for f, d in self.hand.digits.items():
            X = self.axis(d.frame[:3, 0])
            for k, j in enumerate(d.joints):
                body = "thumb_link2" if f == "thumb" else f"{f}_link{k + 1}"
                name = f"{f}_{j.name}"
                hi = math.radians(j.range_deg[1] - j.range_deg[0])
                K = j.stiffness_nmm * MM
                self.items[body].insert(1, f'<joint name="{name}" type="hinge" pos="0 0 0" axis="{_fmt(X)}" '
                                           f'range="0 {hi:.7g}" limited="true" stiffness="{K:.7g}" springref="0" '
                                           f'damping="{K * damp_s:.7g}" armature="1e-6" solreflimit="0.004 1"/>')
                out[name] = (f, j.name, (0.0, hi))
        lo, hi = self.hand.design.joint_ranges.thumb_abduction
        mid = 0.5 * (lo + hi)
        rng = (math.radians(lo - mid), math.radians(hi - mid))
        at = 1 if self.items["thumb_base"] and self.items["thumb_base"][0].startswith("<inertial") else 0
        self.items["thumb_base"].insert(at, f'<joint name="thumb_abduction" type="hinge" pos="0 0 0" '
                                           f'axis="{_fmt(self.axis([0, 0, 1.0]))}" range="{rng[0]:.7g} {rng[1]:.7g}" '
                                           f'limited="true" damping="0.002" armature="1e-6"/>')
        if not any(x.startswith("<inertial") for x in self.items["thumb_base"]):
            self.items["thumb_base"].insert(0, '<inertial pos="0 0 0" mass="0.004" diaginertia="1e-7 1e-7 1e-7"/>')
        out["thumb_abduction"] = ("thumb", "abduction", rng)
        return out

    def tendon_xml(self, tendons) -> tuple[list[str], dict]:
        """<spatial> elements and the actuators' spec per tendon."""
        out, acts, seen = [], {}, 0

        def element(p):
            nonlocal seen
            seen += 1
            body = p.get("body") or "palm"
            body = body if body in self.items else "palm"
            name = f"s{seen}"
            gd = p.get("guide")
            if gd and np.linalg.norm(np.subtract(gd["centre"], p["p"])) > 1e-6:   # a mouth (its centre on the line,
                # its axis along it) wraps nothing: a site
                c = self.rel(body, gd["centre"])
                ax = self.axis(gd["axis"]) * (-1.0 if self.side == "left" else 1.0)
                r = float(gd["radius_mm"]) * MM
                side = c + 2.0 * (self.rel(body, p["p"]) - c)
                self.items[body].append(f'<geom name="w{seen}" type="cylinder" size="{r:.7g} {0.003:g}" pos="{_fmt(c)}" '
                                        f'zaxis="{_fmt(ax)}" contype="0" conaffinity="0" group="4" mass="0"/>')
                self.items[body].append(f'<site name="{name}" pos="{_fmt(side)}" size="0.0003" group="4"/>')
                return f'<geom geom="w{seen}" sidesite="{name}"/>'
            self.items[body].append(f'<site name="{name}" pos="{_fmt(self.rel(body, p["p"]))}" size="0.0005" group="3"/>')
            return f'<site site="{name}"/>'

        for t in tendons:
            branches = split_equaliser(t["points"])
            parts = branches if branches else [t["points"]]
            xml = [f'<spatial name="t_{t["id"]}" width="0.0004" rgba="0.9 0.3 0.2 1">']
            for k, br in enumerate(parts):
                if k:
                    xml.append('<pulley divisor="1"/>')
                xml += [element(p) for p in br]
            xml.append("</spatial>")
            out.append("\n".join(xml))
            palm = [p["p"] for p in t["points"] if (p.get("body") or "palm") == "palm"]
            wrap = route_wrap_rad(palm) if len(palm) > 2 else 0.0
            d = self.hand.digits.get(t["id"])
            if d is not None and d.way_in_wrap_rad:     # the v1 thumb: its guide's turn, the mouth and the root bend
                wrap = digit_wrap_rad(d)
            acts[t["id"]] = {"servo": t["servo"], "gear": 0.5 if branches else 1.0, "mu": float(t.get("mu", 0.15)),
                             "palm_wrap_rad": wrap}
        return out, acts
