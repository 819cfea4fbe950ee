"""The intended contacts and the CadQuery assembly of a part set.

The bodies and their motions (poses) are :mod:`handcad.design.poses`.
"""
from __future__ import annotations

import cadquery as cq

from handcad.core.catalogue import colour
from handcad.design.poses import Pose, body_transforms
from handcad.design.profile import FINGERS
from handcad.parts.geometry import gp_trsf
from handcad.parts.params import PartParams


def contacts(parts, params=None) -> dict[tuple[str, str], tuple[float, float]]:
    """Pairs meant to touch or mate, with their intended (min, max) clearance in mm; all other pairs must not meet.
    ``params``: the PartParams the parts were built with (defaults if None): the strip and sheet pockets'
    side clearance; a servo in its mount takes the mount's own clearance."""
    params = PartParams() if params is None else params
    side_c = params.strip_side_clearance
    names = {p.name: p for p in parts}
    out = {}

    def add(a, b, lo, hi):
        if a in names and b in names:
            out[(a, b)] = (lo, hi)

    v2 = {p.meta.get("digit"): p.meta["joint_gap_mm"] for p in parts if p.meta.get("version") == 2}
    if v2:
        from handcad.parts.digits.contacts import digit_contacts
        from handcad.parts.digits.params import DigitParams
        out.update(digit_contacts(names, DigitParams(), v2))
    for f in (*FINGERS, "thumb"):
        if f in v2:
            continue
        shells = [n for n in names if n.startswith(f"{f}_link") and names[n].family in ("finger_shell", "thumb")]
        for n in shells:
            p = names[n]
            add(n, f"{f}_flexure", 0.0, side_c)
            if n.endswith("_dorsal"):
                add(n, f"{f}_pet", 0.0, side_c)            # the sheet lies in the dorsal half's pocket, on the strip
            gap = p.meta.get("joint_gap_mm", 0.0)
            for m in shells:
                if m > n and m.split("_")[1] == n.split("_")[1]:
                    add(n, m, 0.0, 0.0)                    # halves of one link
                elif m > n:
                    add(n, m, 0.0, gap)                    # across a flexure
            if f != "thumb" and "_link1_" in n:
                add("palm_upper", n, 0.0, gap)             # link 1 on its palm column, across the base flexure
        add(f"{f}_flexure", f"{f}_pet", 0.0, 0.0)
        if f != "thumb":
            add("palm_upper", f"{f}_flexure", 0.0, side_c)
            add("palm_upper", f"{f}_pet", 0.0, side_c)
    if "thumb" not in v2:
        for n in ("thumb_link1_palmar", "thumb_link1_dorsal"):
            add("thumb_base", n, 0.0, 0.0)
        add("thumb_base", "servo_thumb_abduction", 0.0, 0.0)
    for n, p in names.items():
        if p.family == "servo":
            s = n[len("servo_"):]
            mount = names.get(f"servo_mount_{s}")
            if mount is not None:
                add(n, f"servo_mount_{s}", 0.0, float(mount.meta.get("clearance_mm", params.servo_clearance)))
            add(f"pulley_{s}", n, 0.0, 0.0)
            if mount is not None:
                add(f"servo_mount_{s}", mount.meta.get("holder", "palm_lower"), 0.0, 0.0)
    add("palm_lower", "palm_upper", 0.0, 0.0)
    add("palm_lower", "wrist_bay", 0.0, 0.0)
    return out


def to_cq_assembly(parts, design, pose: Pose | None = None, name: str = "hand") -> cq.Assembly:
    """A named assembly of the parts at ``pose`` (open if None), for hand.step / hand.glb."""
    motions = body_transforms(design, pose or Pose.open(design))
    asm = cq.Assembly(name=name)
    for p in parts:
        loc = cq.Location(gp_trsf(motions[p.body]))
        asm.add(p.shape, name=p.name, loc=loc, color=cq.Color(*(v / 255.0 for v in colour(p.material).glb_rgba)))
    return asm


def assembly_record(parts, design) -> dict | str:
    """The set's assembly record (:mod:`handcad.parts.record`), or ``NO_RECORD`` (v1 digits)."""
    from handcad.parts.record import assembly_record as record
    return record(parts, design)
