"""Build, write and check the per-user MuJoCo model of an export folder (see :mod:`handcad.physics.mjcf`)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from handcad.core.errors import InputError
from handcad.core.frames import SIDES, side_matrix
from handcad.core.mesh import read_stl, transformed
from handcad.design import schema as D
from handcad.physics import meshes as MS
from handcad.physics.figures import hand_figures, tension_n
from handcad.physics.mjcf import MM, SimModel, _Builder, _fmt, _parent
from handcad.physics.tendons import tendons_of


class _Parts:
    """The folder's printed parts as :mod:`handcad.physics.meshes` reads them (STLs back in the world)."""

    def __init__(self, folder: Path, manifest: dict, side: str = "right"):
        from types import SimpleNamespace
        S = side_matrix(side)             # the folder's side: its files mirrored back into the right hand's frame
        self.parts = {}
        for p in manifest["parts"]:
            if not p.get("file") or p["family"] in ("servo",):
                continue
            path = folder / p["file"]
            if not path.is_file():
                raise InputError("part file", str(path), "missing (run handcad check)")
            T = np.asarray(p["print_transform"], float)
            self.parts[p["name"]] = SimpleNamespace(
                name=p["name"], family=p["family"], material=p["material"], quantity=p["quantity"], body=p["body"],
                meta=p.get("meta") or {}, mesh_world=transformed(read_stl(path), S @ np.linalg.inv(T)))


def read_folder(folder: Path) -> tuple:
    """(design, manifest, calibration) of an export folder."""
    from handcad.check.model import read_manifest
    folder = Path(folder)
    manifest = read_manifest(folder)
    design = D.loads((folder / "opt.json").read_text(encoding="utf-8"), source=str(folder / "opt.json"))
    cal_path = folder / "calibration.json"
    cal = json.loads(cal_path.read_text(encoding="utf-8")) if cal_path.is_file() else None
    return design, manifest, cal


def _tree(b: _Builder) -> str:
    children = {}
    for body in b.origins:
        if body != "palm":
            children.setdefault(_parent(body), []).append(body)

    def emit(body, depth):
        pos = b.origins[body] - b.origins[_parent(body)]
        inner = "\n".join(b.items[body] + [emit(c, depth + 1) for c in sorted(children.get(body, []))])
        return f'<body name="{body}" pos="{_fmt(pos * MM)}">\n{inner}\n</body>'
    return "\n".join(b.items["palm"] + [emit(c, 1) for c in sorted(children.get("palm", []))])


def _actuators(b: _Builder, acts: dict, cal: dict | None) -> tuple[list[str], dict]:
    hand, err = b.hand, math.radians(float(b.proto["servo_error_deg"]))
    per_servo = {}
    for tid, a in acts.items():
        per_servo.setdefault(a["servo"], []).append(tid)
    xml, spec = [], {}
    for servo, tids in sorted(per_servo.items()):
        F = tension_n(hand, servo) / len(tids)                # a rigid pulley shares its tension
        R = hand.pulley_radius_mm[servo] * MM
        for tid in tids:
            a = acts[tid]
            Fmax = F * math.exp(-a["mu"] * a["palm_wrap_rad"]) / a["gear"]
            kp = Fmax / (R * err * a["gear"])
            xml.append(f'<position name="a_{tid}" tendon="t_{tid}" gear="{a["gear"]:g}" kp="{kp:.7g}" '
                       f'kv="{kp * 0.004:.7g}" forcelimited="true" forcerange="{-Fmax:.7g} 0" ctrllimited="false"/>')
            spec.setdefault(servo, []).append({"actuator": f"a_{tid}", "tendon": f"t_{tid}", "gear": a["gear"],
                                               "force_max_n": Fmax})
    ab = hand.servos["thumb_abduction"].stall_torque_nmm * MM
    xml.append(f'<position name="a_thumb_abduction" joint="thumb_abduction" kp="{ab / err:.7g}" kv="{ab / err * 0.01:.7g}" '
               f'forcelimited="true" forcerange="{-ab:.7g} {ab:.7g}" ctrllimited="false"/>')
    spec["thumb_abduction"] = [{"actuator": "a_thumb_abduction", "joint": "thumb_abduction", "torque_max_nm": ab}]
    return xml, spec


def hand_xml(b: _Builder, body_xml: str, tendon_xml: list[str], act_xml: list[str], extra_world: str = "",
             extra_assets: str = "") -> str:
    p = b.proto
    return "\n".join([
        f'<mujoco model="handcad {b.hand.design.name} {b.side}">',
        '<compiler angle="radian" autolimits="true" meshdir="meshes"/>',
        f'<option timestep="{float(p["timestep_s"]):g}" gravity="0 0 0" integrator="implicitfast" cone="elliptic" '
        f'impratio="10" noslip_iterations="2"/>',
        '<visual><global offwidth="800" offheight="600"/></visual>',
        "<asset>", *b.mesh_xml, extra_assets, "</asset>",
        "<worldbody>", '<light pos="0 -0.4 0.4" dir="0 1 -1"/>', body_xml, extra_world, "</worldbody>",
        "<tendon>", *tendon_xml, "</tendon>",
        "<actuator>", *act_xml, "</actuator>", "</mujoco>"])


def build(folder: Path, side: str | None = None, hand=None) -> SimModel:
    """The MuJoCo model of an export folder (not written; see :func:`write`): the hand as built (``side``
    None: the folder's opt.json side), or the other side's mirror image. ``hand``: figures to use instead of
    the folder's (tests change a servo or a pulley)."""
    if side is not None and side not in SIDES:
        raise InputError("side", side, "right or left")
    folder = Path(folder)
    design, manifest, cal = read_folder(folder)
    side = side or design.side
    hand = hand or hand_figures(design, manifest["parts"], cal, manifest.get("assembly"))
    parts = _Parts(folder, manifest, design.side)
    b = _Builder(hand, side)
    b.add_mesh_geoms(MS.collision_pieces(parts), MS.body_inertials(parts))
    joints = b.joints()
    tendon_xml, acts = b.tendon_xml(tendons_of(hand))
    act_xml, spec = _actuators(b, acts, cal)
    body_xml = _tree(b)
    sm = SimModel(hand_xml(b, body_xml, tendon_xml, act_xml), b.assets, side, hand, spec, joints)
    sm.info = {"builder": b, "body_xml": body_xml, "tendon_xml": tendon_xml, "act_xml": act_xml,
               "calibration": cal, "tendons": tendons_of(hand)}
    return sm


def compile_model(sm: SimModel, xml: str | None = None):
    import mujoco
    return mujoco.MjModel.from_xml_string(xml or sm.xml, dict(sm.assets))


def excursions(sm: SimModel, mjm=None) -> dict:
    """Per servo: the model's tendon excursion open -> closed (mm, actuator length) beside calibration.json's."""
    import mujoco
    mjm = mjm or compile_model(sm)
    d = mujoco.MjData(mjm)
    mujoco.mj_forward(mjm, d)
    open_len = d.actuator_length.copy()
    for name, (_, _, (lo, hi)) in sm.joints.items():
        if name != "thumb_abduction":
            d.qpos[mjm.joint(name).qposadr[0]] = hi
    mujoco.mj_forward(mjm, d)
    closed = d.actuator_length.copy()
    cal = (sm.info.get("calibration") or {}).get("servos", {})
    out = {}
    for servo, acts in sm.actuators.items():
        if servo == "thumb_abduction":
            continue
        for a in acts:
            k = mjm.actuator(a["actuator"]).id
            model_mm = (open_len[k] - closed[k]) / MM
            tid = a["tendon"][2:]
            entry = cal.get(servo, {})
            ref = entry.get("tendon", {}).get(tid, {}).get("excursion_mm", entry.get("excursion_mm"))
            out[a["actuator"]] = {"servo": servo, "model_mm": model_mm, "calibration_mm": ref,
                                  "error": None if not ref else model_mm / ref - 1.0,
                                  "open_length_m": float(open_len[k])}
    return out


def sim_folder(sm: SimModel, folder: Path) -> Path:
    """Where a model's files go: sim/ for the hand as built, sim/<side>/ for the other side's mirror image."""
    sim = Path(folder) / "sim"
    return sim if sm.side == sm.hand.design.side else sim / sm.side


def write(sm: SimModel, folder: Path) -> Path:
    """hand.xml and meshes/ in :func:`sim_folder` (sim/ for the hand as built; the other side's mirror image,
    ``handcad simulate --side``, in sim/<side>/ with its own meshes)."""
    sim = sim_folder(sm, folder)
    (sim / "meshes").mkdir(parents=True, exist_ok=True)
    for name, data in sorted(sm.assets.items()):
        (sim / "meshes" / name).write_bytes(data)
    path = sim / "hand.xml"
    path.write_text(sm.xml + "\n", encoding="utf-8")
    return path
