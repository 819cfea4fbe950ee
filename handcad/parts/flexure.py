"""The TPU flexure strip: one continuous strip per finger (or thumb), palm mount to tip.

Local link frame (handcad.design.kinematics finger frame): X flexion axis, Y dorsal,
Z along the straight finger, origin at the base joint. The strip is centred on
the Y = 0 sandwich plane. The base joint's section is narrowed by side notches over
the free flexure length to ``base_joint_width_ratio`` of its width and thinned by a
notch in each face (alike, so its neutral plane stays on Y = 0) of
``base_joint_layers_off`` whole print layers (a slicer samples each layer at its
mid-height, so a notch between layer boundaries would print as the next layer): its
bending stiffness (w t^3) is 0.6 x (0.8 / 1.2)^3 = 0.18 of the distal joint's TPU,
and the base bends first. The strip prints dorsal face down: the dorsal notch is the
first layer left out under the joint, a 3 mm bridge over it.
"""
from __future__ import annotations

from handcad.parts.geometry import box, cut


def strip_shape(width, thickness, z0, z1, notch_centre, notch_length, notch_width, notch_thickness=None):
    """Strip from z0 to z1, width along X, thickness along Y; one thinned section at notch_centre.

    ``notch_width`` / ``notch_thickness`` are the remaining width / thickness at the thinned section
    (None: not thinned that way; both None: no notch).
    """
    s = box(-width / 2, width / 2, -thickness / 2, thickness / 2, z0, z1)
    if notch_width is None and notch_thickness is None:
        return s
    zn0, zn1 = notch_centre - notch_length / 2, notch_centre + notch_length / 2
    over = 1.0  # the notch tools reach past the strip's sides and faces
    wn = width if notch_width is None else notch_width
    tn = thickness if notch_thickness is None else notch_thickness
    tools = []
    if wn < width:
        tools += [box(-width / 2 - over, -wn / 2, -thickness, thickness, zn0, zn1),
                  box(wn / 2, width / 2 + over, -thickness, thickness, zn0, zn1)]
    if tn < thickness:
        tools += [box(-width, width, tn / 2, thickness, zn0, zn1), box(-width, width, -thickness, -tn / 2, zn0, zn1)]
    return cut(s, *tools) if tools else s


def strip_volume(width, thickness, length, notch_length, notch_width, notch_thickness=None):
    """Analytic volume of :func:`strip_shape`: L W T minus the notched ring round the thinned section."""
    if notch_width is None and notch_thickness is None:
        return length * width * thickness
    wn = width if notch_width is None else notch_width
    tn = thickness if notch_thickness is None else notch_thickness
    return length * width * thickness - notch_length * (width * thickness - wn * tn)
