"""Can the parts stage build a design? Its layout answers without the CAD kernel's solids: the optimizer's
repair step (:func:`handcad.optimize.run.optimize`'s ``accept``) asks it of each ranked GA member.

:func:`refusal` runs what decides, in the build's own order and with its own functions: the fingers'
sections (:func:`handcad.parts.finger.finger_geometries`), the palm's plan (servos, sweeps, the "palm" layout;
:func:`handcad.parts.palm.plan.plan_palm`) and, for a hand too small for that, the wrist bay's cable holes and
routes (:func:`handcad.parts.palm.layout.plan_bay`). A design it takes is laid out by the build exactly as here
(the same functions, the same inputs); the export's checks on the finished parts still run on it.
"""
from __future__ import annotations

from functools import partial

from handcad.core.errors import InputError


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
        pp = plan_palm(design, geoms, params, hw)
        if pp.place is None:
            plan_bay(pp.radii, hw, params, pp.foot, pp.z_bot, pp.ab, pp.r_notch, pp.r_hole, pp.r_tube,
                     partial(bay_router, pp))
    except InputError as err:
        return str(err)
    return None
