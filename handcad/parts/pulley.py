"""Cable pulleys: a grooved drum screwed to the servo horn, one per cable servo.

Radius: the tendon excursion of full flexion is the sum over the flexures the
cable crosses of (moment arm) x (joint travel, rad); the groove radius makes
the used share of the servo's travel cover it (never below the hub needed
over the horn screws).
"""
from __future__ import annotations

import math

from handcad.parts.geometry import cut, cylinder, fuse

CHAMFER_DEG = 40.0    # the upper flange's underside, from the vertical: inside the 45 deg rule by what a tessellated
                      # cone's facets lean past it


def pulley_radius(excursion_mm, servo, params, screw_clearance_d) -> tuple[float, float]:
    """(radius, radius needed by the travel) for an excursion in mm."""
    need = excursion_mm / (math.radians(servo.travel_deg) * params.servo_travel_use)
    hub = servo.horn_screw_circle_mm + screw_clearance_d / 2 + params.pulley_flange_thickness
    return max(need, params.pulley_min_radius, hub), need


def chamfer_height(params) -> float:
    return params.pulley_top_flange / math.tan(math.radians(CHAMFER_DEG))


def pulley_height(params) -> float:
    return params.pulley_flange_thickness + params.pulley_groove_width + chamfer_height(params) + params.pulley_top_rim


def groove_z(servo, params) -> float:
    """Servo-frame z of the groove's mid-plane (the cable plane)."""
    return servo.horn_top + params.pulley_flange_thickness + params.pulley_groove_width / 2


def pulley_local(radius, servo, params, screw_clearance_d):
    """The pulley in the servo frame, sitting on the horn's top face (and so printed: the lower flange on the
    bed): the lower flange, the groove, and the upper flange whose underside rises at :data:`CHAMFER_DEG` from
    the vertical from the groove to its rim, so nothing overhangs."""
    import cadquery as cq
    z0 = servo.horn_top
    ft, gw, tf = params.pulley_flange_thickness, params.pulley_groove_width, params.pulley_top_flange
    R = radius + params.pulley_flange
    z1 = z0 + ft + gw                                    # the groove's top, where the chamfer starts
    top = z0 + pulley_height(params)
    hc = chamfer_height(params)
    chamfer = cq.Solid.makeCone(radius, radius + tf, hc + 0.01, cq.Vector(0, 0, z1 - 0.01), cq.Vector(0, 0, 1))
    p = fuse(cylinder(R, (0, 0, z0), (0, 0, z0 + ft)),
             cylinder(radius, (0, 0, z0 + ft - 0.01), (0, 0, z1)),
             chamfer,
             cylinder(radius + tf, (0, 0, z1 + hc), (0, 0, top)))
    holes = [cylinder(screw_clearance_d / 2, (x, 0, z0 - 1), (x, 0, top + 1))
             for x in (-servo.horn_screw_circle_mm, 0.0, servo.horn_screw_circle_mm)]
    return cut(p, *holes)
