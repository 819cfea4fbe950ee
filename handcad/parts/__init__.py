"""CadQuery part builders, one module per part family, and the assembly.

``build_parts(design)`` returns every :class:`Part` of one hand, each ONE solid
in WORLD coordinates (handcad.design.kinematics frame) at the open pose
(:meth:`handcad.design.poses.Pose.open`: fingers straight, thumb flexion at
its range minimum, thumb abduction at the middle of its range: -90 deg, the
thumb plane pointing palmar, for the paper's ranges).

``meta["fasteners"]``: screws received by the part, {key: count}; keys are the
``[screw.*]`` keys of templates/hardware.toml plus "servo_tab" and
"servo_horn" (bag screws of the servo), see the note there. The palm pieces
are pocketed by the fingers' and the thumb's swept regions
(:mod:`handcad.parts.clearance`); :mod:`handcad.check.motion` checks the motion.
"""
from __future__ import annotations

from handcad.parts.part import Part


def build_parts(design, params=None, hardware=None) -> list[Part]:
    """All parts of the hand of ``design`` (a HandDesign); ``params`` a PartParams (defaults if None)."""
    from handcad.core.catalogue import load_hardware
    from handcad.parts import finger, palm, thumb
    from handcad.parts.params import PartParams

    params = PartParams() if params is None else params
    if not isinstance(params, PartParams):
        raise _input_error("params", type(params).__name__, "must be a handcad.parts.params.PartParams")
    params.check()
    hw = load_hardware() if hardware is None else hardware
    parts: list[Part] = []
    geoms = finger.finger_geometries(design, params, hw)
    if params.digits_version == 2:
        from handcad.parts.digits import build_finger_v2, build_thumb_v2
        build_finger = lambda f, g: build_finger_v2(design, f, params, hw)
        build_thumb = lambda: build_thumb_v2(design, params, hw)
    else:
        build_finger = lambda f, g: finger.build_finger(design, f, g, params, hw)
        build_thumb = lambda: thumb.build_thumb(design, params, hw)
    for f, g in geoms.items():
        parts += build_finger(f, g)
    palm_parts = palm.build_palm(design, geoms, params, hw)
    parts += build_thumb()
    parts += palm_parts
    names = [p.name for p in parts]
    assert len(names) == len(set(names)), "part names must be unique"
    return parts


def _input_error(field_, value, allowed):
    from handcad.core.errors import InputError
    return InputError(field_, value, allowed)
