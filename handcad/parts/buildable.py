"""Can the parts stage build a design? The optimizer's repair step (:func:`handcad.optimize.run.optimize`'s
``accept``) asks :func:`refusal` of each ranked GA member, best first.

It runs what decides, with the build's own functions, cheapest first: the fingers' sections
(:func:`handcad.parts.finger.finger_geometries`); the digits closing together (:func:`closing_refusal`: the
finger and thumb link shells, built and meshed as for the export, moved through the motion check's closing
sweep: the thumb must not run into a finger); the palm's plan (servos, sweeps, the "palm" layout;
:func:`handcad.parts.palm.plan.plan_palm`) and, for a hand too small for that, the wrist bay's cable holes
and routes (:func:`handcad.parts.palm.layout.plan_bay`). A design it takes is laid out by the build exactly as
here; the export's checks on the finished parts still run on it.
"""
from __future__ import annotations

from functools import partial

import numpy as np

from handcad.core.errors import HandcadError
from handcad.core.tolerances import TOLERANCES

CLOSING_MARGIN = 0.5     # closing_refusal refuses at this x the check's collision tolerance: its meshes are the
                         # CAD's, the check's are read back from the written STLs


def refusal(design, params=None, hw=None) -> str | None:
    """Why the parts stage cannot lay out ``design`` (the message of its refusal), or None when it can."""
    from handcad.core.catalogue import load_hardware
    from handcad.parts import finger
    from handcad.parts.palm.layout import plan_bay
    from handcad.parts.palm.plan import plan_palm
    from handcad.parts.palm.routes import bay_router
    from handcad.parts.params import PartParams

    params = PartParams() if params is None else params
    hw = load_hardware() if hw is None else hw
    try:
        geoms = finger.finger_geometries(design, params, hw)
        why = closing_refusal(design, geoms, params, hw)
        if why is not None:
            return why
        pp = plan_palm(design, geoms, params, hw)
        if pp.place is None:
            plan_bay(pp.radii, hw, params, pp.foot, pp.z_bot, pp.ab, pp.r_notch, pp.r_hole, pp.r_tube,
                     partial(bay_router, pp))
    except HandcadError as err:
        return str(err)
    return None


def closing_refusal(design, geoms, params, hw) -> str | None:
    """Does the thumb run into a finger while the digits close together (the motion check's closing sweep,
    :func:`handcad.design.poses.closing_sweep`)? The reason, or None.

    The finger shells and the thumb's two links are built and meshed as for the export (the thumb's cable
    entry hole at its default place: a hole only takes material away) and moved by
    :func:`handcad.design.poses.body_transforms`; a thumb part and a finger part (not a pinch pair,
    :func:`handcad.design.poses.allowed_touch`) overlapping by more than ``CLOSING_MARGIN`` x the collision
    tolerance at any step refuse the design.
    """
    import manifold3d

    from handcad.core.mesh import matrix3x4, to_manifold
    from handcad.design.poses import Pose, allowed_touch, body_transforms, closing_sweep
    from handcad.parts import finger, thumb
    from handcad.parts.palm.layout import boxes_overlap
    from handcad.parts.tessellate import tessellate

    shells = [p for f, g in geoms.items() for p in finger.build_finger(design, f, g, params, hw)
              if p.family == "finger_shell"]
    thumbs = [p for p in thumb.build_thumb(design, params, hw) if p.body in ("thumb_link1", "thumb_link2")]
    man = {p.name: to_manifold(tessellate(p.shape)) for p in shells + thumbs}
    bad = [n for n, m in man.items() if m.status() != manifold3d.Error.NoError or m.is_empty()]
    if bad:
        return f"{', '.join(sorted(bad))}: not one closed mesh (the closing sweep cannot be measured)"
    limit = CLOSING_MARGIN * TOLERANCES.collision_mm3
    worst = (0.0, "", "", "")
    for label, pose in closing_sweep(Pose.open(design), Pose.closed(design)):
        T = body_transforms(design, pose)
        moved = {p.name: man[p.name].transform(matrix3x4(T[p.body])) for p in shells + thumbs}
        box = {n: np.asarray(m.bounding_box(), float).reshape(2, 3) for n, m in moved.items()}
        for a in thumbs:
            for b in shells:
                if allowed_touch(a.body, b.body):
                    continue
                if not boxes_overlap(box[a.name], box[b.name], 0.0):
                    continue
                vol = float((moved[a.name] ^ moved[b.name]).volume())
                if vol > worst[0]:
                    worst = (vol, a.name, b.name, label)
    if worst[0] > limit:
        vol, a, b, label = worst
        return (f"motion_collision {a} x {b}: {vol:.3g} mm3 at {label} (the digits closing together; limit "
                f"{limit:g} mm3)")
    return None
