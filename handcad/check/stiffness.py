"""The flexure joints' stiffness, measured on the strip and PET meshes (the record's ``flexures``).

Per joint: both meshes moved into the digit frame (``frame``: digit -> world; X the flexion axis, Y
dorsal, Z along the digit) and cut by the plane z = ``z_mm`` (manifold3d's slice: trimesh's section
needs networkx). Each layer's section: width = the X extents of its pieces, summed; thickness = the
largest Y extent. K = :func:`handcad.design.flexure.joint_stiffness` ([(E, w, t) per layer],
``free_length_mm``) with E from the record's ``moduli_mpa`` by the part's material (Howell & Midha's
pseudo-rigid-body model, K = sum E I / L).

``stiffness`` per digit joint (figure K in N mm/rad, limit > 0: a joint must have a section) and
``stiffness_ratio`` per digit with both joints: K_base / K_distal <= :data:`~handcad.check.limits.STIFFNESS_RATIO_MAX`
(the base joint is the softer one).

``base_bends_first`` (with or without an assembly record: one cable channel with the moment arm
r_base at the base joint and r_distal at the distal one, the shells' ``base_moment_arm_mm`` and
``cable_moment_arm_mm``, which the ``cable_channel`` probe checks are built): closing freely, each joint stops
where T r = K q, so the base reaches :data:`~handcad.check.limits.BASE_FIRST_FRACTION` of its range before the
distal joint reaches :data:`~handcad.check.limits.DISTAL_LATER_FRACTION` of its own when
K_base / K_distal < (0.1 x distal range) / (0.5 x base range) x r_base / r_distal (0.218 x r_base / r_distal
for 110 and 120 deg: the paper's Fig. 7e, in statics; the simulation's closing adds the links' inertia).
"""
from __future__ import annotations

import numpy as np

from handcad.check.report import Report
from handcad.core.mesh import matrix3x4
from handcad.design.flexure import joint_stiffness


def section(man, frame, z: float) -> tuple[float, float, int]:
    """(summed X width, largest Y thickness, pieces) of a solid cut at z of the frame (digit -> world)."""
    local = man.transform(matrix3x4(np.linalg.inv(np.asarray(frame, float))))
    cut = local.slice(float(z))
    if cut.is_empty():
        return 0.0, 0.0, 0
    pieces = cut.decompose()
    bounds = [p.bounds() for p in pieces]
    return float(sum(b[2] - b[0] for b in bounds)), float(max(b[3] - b[1] for b in bounds)), len(pieces)


def joint_layers(fx, model, moduli: dict) -> tuple[list, list]:
    """The layers [(E, w, t)] of one joint, and a note per layer; KeyError names a missing modulus."""
    layers, notes = [], []
    for name in (fx.strip, fx.pet):
        if name is None:
            continue
        g = model.parts[name]
        if g.material not in moduli:
            raise KeyError(f"no modulus for {g.material} ({name}) in moduli_mpa")
        w, t, n = section(g.manifold, fx.frame, fx.z_mm)
        layers.append((moduli[g.material], w, t))
        notes.append(f"{name} {g.material} w {w:.2f} x t {t:.2f} mm" + (f" ({n} pieces)" if n > 1 else ""))
    return layers, notes


def stiffness_checks(model, assembly, limits) -> Report:
    """The record's flexures: ``stiffness``, ``stiffness_ratio`` and ``base_bends_first`` (the shells' moment arms)."""
    rep, K = _stiffness(model, assembly, limits)
    base_first_rows(model, K, rep)
    return rep


def _stiffness(model, assembly, limits) -> tuple[Report, dict]:
    """The rows, and K per (digit, joint) in N mm/rad."""
    rep = Report()
    K = {}
    for fx in assembly.flexures:
        who = (f"{fx.digit}_{fx.joint}", fx.strip) + ((fx.pet,) if fx.pet else ())
        missing = [n for n in (fx.strip, fx.pet) if n and n not in model.parts]
        if missing:
            rep.add("stiffness", who, False, None, "> 0", "N mm/rad", f"missing: {', '.join(missing)}")
            continue
        try:
            layers, notes = joint_layers(fx, model, assembly.moduli_mpa)
        except KeyError as err:
            rep.add("stiffness", who, False, None, "> 0", "N mm/rad", str(err.args[0]))
            continue
        k = joint_stiffness(layers, fx.free_length_mm)
        K[(fx.digit, fx.joint)] = k
        rep.add("stiffness", who, k > 0, k, "> 0", "N mm/rad",
                f"at z {fx.z_mm:g} mm, free length {fx.free_length_mm:g} mm: " + "; ".join(notes))
    for digit in sorted({d for d, _ in K}):
        if (digit, "base") in K and (digit, "distal") in K:
            kb, kd = K[(digit, "base")], K[(digit, "distal")]
            ratio = kb / kd if kd > 0 else float("inf")
            rep.add("stiffness_ratio", (digit,), ratio <= limits.stiffness_ratio_max, ratio, limits.stiffness_ratio_max,
                    "base/distal", f"K base {kb:.3g}, distal {kd:.3g} N mm/rad")
    rep.info["stiffness"] = {f"{d}_{j}": k for (d, j), k in sorted(K.items())}
    return rep, K


def finger_arms(model) -> dict:
    """{finger: (r_base, r_distal)} mm from the shells' meta (a shell without ``base_moment_arm_mm``: equal)."""
    out = {}
    for g in model.parts.values():
        f, r = g.meta.get("finger"), g.meta.get("cable_moment_arm_mm")
        if g.family == "finger_shell" and f is not None and r is not None:
            out[f] = (float(g.meta.get("base_moment_arm_mm", r)), float(r))
    return out


def base_first_rows(model, K: dict, rep: Report) -> None:
    """``base_bends_first`` per finger with both joints (see the module's notes)."""
    from handcad.check.limits import BASE_FIRST_FRACTION, DISTAL_LATER_FRACTION
    jr = model.design.joint_ranges
    span_b = jr.finger_proximal[1] - jr.finger_proximal[0]
    span_d = jr.finger_distal[1] - jr.finger_distal[0]
    arms = finger_arms(model)
    for digit in sorted({d for d, _ in K}):
        if (digit, "base") in K and (digit, "distal") in K and K[(digit, "distal")] > 0 and digit in arms:
            r_b, r_d = arms[digit]
            bound = (DISTAL_LATER_FRACTION * span_d) / (BASE_FIRST_FRACTION * span_b) * r_b / r_d
            ratio = K[(digit, "base")] / K[(digit, "distal")]
            rep.add("base_bends_first", (digit,), ratio < bound, ratio, bound, "K base/distal",
                    f"closing freely the base reaches {BASE_FIRST_FRACTION:g} of {span_b:g} deg before the distal "
                    f"joint reaches {DISTAL_LATER_FRACTION:g} of {span_d:g} deg when K_base / K_distal < {bound:.3f} "
                    f"(cable moment arms {r_b:.2f} mm at the base, {r_d:.2f} mm at the distal joint)")


def parts_flexures(model) -> list:
    """A set without an assembly record: the v2 digits' joints from their strip's ``flexures`` records
    (:func:`handcad.parts.digits.joints.flexure_records`); the v1 fingers' two joints from the strip's meta
    (``finger``, ``joints_z_mm`` = [base, distal] in the finger frame, ``joint_gap_mm`` = the free length),
    its PET sheet the ``pet_insert`` of the same finger, the frame the design's finger base. Parts without
    that meta give none."""
    from handcad.check.record import Flexure
    from handcad.design import kinematics
    pets = {g.meta.get("finger"): n for n, g in model.parts.items() if g.family == "pet_insert"}
    out = []
    for name, g in sorted(model.parts.items()):
        if g.family == "flexure" and g.meta.get("flexures"):     # the v2 digits: the strip's own joint records
            out += [Flexure(r["digit"], r["joint"], float(r["z_mm"]), float(r["free_length_mm"]), r["strip"],
                            r.get("pet"), np.asarray(r["frame"], float)) for r in g.meta["flexures"]]
            continue
        f, zs, gap = g.meta.get("finger"), g.meta.get("joints_z_mm"), g.meta.get("joint_gap_mm")
        if g.family != "flexure" or f is None or not zs or len(zs) != 2 or not gap or model.design is None:
            continue
        frame = kinematics.finger_base2world(model.design, f)
        for joint, z in zip(("base", "distal"), zs):
            out.append(Flexure(f, joint, float(z), float(gap), name, pets.get(f), frame))
    return out


def parts_stiffness_checks(model, limits) -> Report:
    """``stiffness`` and ``stiffness_ratio`` of a set without an assembly record, measured on its strip and PET
    meshes as for a recorded one; the moduli are templates/materials.toml's."""
    from types import SimpleNamespace

    from handcad.core import templates
    flexures = parts_flexures(model)
    if not flexures:
        return Report()
    mats = templates.load("materials")
    moduli = {k: float(v["modulus_mpa"]) for k, v in mats.items() if isinstance(v, dict) and "modulus_mpa" in v}
    rep, K = _stiffness(model, SimpleNamespace(flexures=flexures, moduli_mpa=moduli), limits)
    base_first_rows(model, K, rep)
    return rep
