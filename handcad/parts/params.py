"""Every dimension that shapes a printed part, named once (:class:`PartParams`).

Geometry modules read their numbers from :class:`PartParams` (printed
features) and :class:`handcad.core.catalogue.Hardware` (catalogue figures).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from handcad.core.errors import InputError
from handcad.design.linkmin import DEFAULT as LINK


DIGITS_VERSIONS = (1, 2)      # PartParams.digits_version: the fingers and thumb a part set is built with


@dataclass(frozen=True)
class PartParams:
    """Printed-part dimensions, mm and degrees. ``PartParams()`` is the default set."""
    # links
    digits_version: int = 1               # 1: the fingers and thumb of handcad.parts.finger / thumb; 2: the v2 digits
                                          # (handcad.parts.digits: screwed into the palm, tip tensioners, pads)
    finger_thickness: float = LINK.thickness   # 8 mm palmar-dorsal, the paper's figure (design/linkmin.py)
    thumb_thickness: float = 10.0
    finger_width: float = 14.0            # along the flexion axis; reduced to fit the finger spacing
    thumb_width: float = 16.0
    finger_side_gap: float = 2.0          # least gap between neighbouring fingers (open pose)
    finger_width_min: float = 9.0
    # flexure joints
    joint_gap: float = LINK.joint_gap     # 3 mm free flexure length between link ends, at the strip plane
    joint_stop_margin_deg: float = LINK.stop_margin_deg   # 2 deg: a wedge opens this much beyond half the range
    # The base joint bends first (the paper's Fig. 7e: "we decreased the stiffness of the flexure joint at the base
    # ... by removing some material from the Ninjaflex part"). Closing freely, the base reaches half of its 110 deg
    # before the distal joint a tenth of its 120 deg when K_base / K_distal < 0.218 x r_base / r_distal
    # ((0.1 x 120) / (0.5 x 110) x the cable moment arms). The cable runs 2.6 mm out at the base joint and 2.0 mm
    # at the distal one (parts/finger.py: as far out as the palmar wall allows, and as close as the strip's), so
    # the bound is 0.284. The strip is narrowed at the base joint and thinned by whole print layers (a slicer
    # samples each layer at mid-height: a notch between layer boundaries prints as if it were not there), TPU
    # 0.6 x (0.8 / 1.2)^3 = 0.18 of the strip's stiffness, and the PET relief is sized for the target below:
    # about half the bound, because the simulation's closing (the servo accelerating the whole finger on the
    # base joint's soft spring) needs that margin for the base to lead (0.19 let the middle finger's distal
    # joint lead by 23 ms in the paper design; 0.15 leads by 36-58 ms).
    base_joint_width_ratio: float = 0.6   # strip width at the base joint / the strip's width
    base_joint_layers_off: int = 1        # TPU print layers (materials.toml [tpu.print]) off each face there
    pet_relief_rail: float = 0.8          # PET side rails left across the base joint's window (each, at most)
    base_stiffness_ratio_target: float = 0.15   # K_base / K_distal the PET relief is sized for (< 0.284, above)
    strip_side_clearance: float = 0.3     # strip/PET pocket, each side
    strip_mount_length: float = 10.0      # strip length clamped in the palm column
    tip_wall: float = 2.0                 # shell material beyond the strip end at the tip
    # cable
    cable_channel_clearance: float = 0.7  # channel diameter = cable + this
    cable_wall: float = 0.8               # material between strip pocket and channel
    anchor_diameter: float = LINK.anchor_diameter   # 3 mm knot hole at the tip anchor
    anchor_from_tip: float = LINK.anchor_from_tip   # 5 mm: anchor hole axis from the fingertip
    # screws and walls
    screw_edge_wall: float = 1.0          # from a clamping hole to the shell side
    screw_floor: float = 0.8              # below a blind tap hole
    palm_wall: float = 3.0
    palm_floor: float = 3.0
    column_depth: float = 12.0            # finger mount column below the base joint (> strip_mount_length)
    lug_size: float = 8.0                 # palm fastening lugs, square
    lug_height: float = 5.0
    flange_thickness: float = 4.0         # wrist flange
    flange_margin: float = 8.0            # flange beyond the palm footprint
    rim_thickness: float = 8.0            # palm_lower's top rim, tapped for the lid's screws: the thread engagement
                                          # rule (2 x d = 5 mm for M2.5) plus the length series' 2 mm step and the tip's 0.3
    bay_flange_thickness: float = 8.0     # the wrist bay's top flange, tapped for the palm's base-plate screws (as the rim)
    # servos and pulleys
    servo_clearance: float = 0.3          # servo body in its mount cut-out
    part_clearance: float = 1.0           # between servos/pulleys/horns and anything else
    mount_plate_thickness: float = 3.0
    mount_plate_margin: float = 1.5       # plate beyond the flange outline (wall beside the case cut-out: this - servo_clearance)
    mount_boss_depth: float = 7.0         # a mount's screw boss, from its wall along the wall screw: the M2's 4 mm
                                          # thread (2 x d) + the tip's 0.3 + the floor's 0.8 + the series' 2 mm step
    mount_boss_extra: float = 3.0         # the boss beyond the plate's face away from the flange (6 mm with the plate)
    mount_boss_wall: float = 1.6          # at least this round the wall screw's pilot across the boss
    pulley_min_radius: float = 5.0        # groove radius lower bound (hub over the horn screws)
    pulley_flange: float = 1.5            # the lower flange's height over the groove
    pulley_flange_thickness: float = 1.0  # the lower flange (on the bed when printed)
    pulley_groove_width: float = 1.5
    pulley_top_flange: float = 1.0        # the upper flange's height over the groove: its underside a chamfer
    pulley_top_rim: float = 0.4           # (parts/pulley.py) up from the groove (it prints without support), then a rim
    pulley_anchor_hole_ratio: float = 3.0   # the cable anchor's hole from the groove into the pulley, x cable diameter
    pulley_knot_bore_ratio: float = 6.0     # the bore the cable's stopper knot sits in (opening on the top face), x cable
                                            # diameter (a double overhand knot in 0.5 mm braid is about 2 mm across)
    pulley_anchor_wall: float = 0.8         # the knot bore's wall to the groove floor and to the horn screws' heads
    servo_travel_use: float = 0.8         # share of the servo's travel used for full flexion
    guide_tube_wall: float = 1.2          # printed guide tube around a cable hole rising from the palm floor
    fleet_margin_deg: float = 1.0         # a cable leaves its pulley at least this far inside the fleet-angle limit
    bay_shift_step: float = 0.5           # wrist-bay layout: search step of its sideways shift (cable holes)
    # thumb
    thumb_hub_height: float = 4.0         # thumb base hub on the abduction horn
    thumb_clearance: float = 2.0          # palm around the turning thumb
    thumb_hub_radius_max: float = 20.0    # a flat metacarpal (small theta_2t) overhangs the hub beyond this
    feather_angle_deg: float = 30.0       # a swept pocket's end meeting a palm wall face at a shallower angle leaves a
                                          # feather edge: the pocket is widened past the wall there
    pocket_skin: float = 0.8              # a pocket (swept region, cable hole) ending inside a palm wall leaves at least
                                          # this much wall to the face it does not cut (the printable wall), else it
                                          # is cut through the wall there
    pocket_skin_margin: float = 0.1       # ... plus this (tessellation of round tools, checker sampling)
    skin_cut_island_max: float = 5.0      # mm3: a plate's skin cut (palm lid) may drop pieces up to this; a cut that
                                          # would cut off more is not made (the thin wall stays, the check refuses it)
    web_island_max: float = 200.0         # mm3: a thin-web cut may drop a piece it cuts off up to this (a flange corner
                                          # left hanging on a web), never one holding a screw boss (parts.palm.webs)
    thumb_band_wall: float = 1.5          # a thumb band whose outer radius ends in the palm's back wall (or just past
                                          # its outer face, crossing it at a feather angle): the wall moves out to end
                                          # this far beyond the band radius (>= pocket_skin + pocket_skin_margin)
    thumb_chimney_height: float = 5.0     # the chimney's top (the thumb cable's mouth, on the abduction axis) at least this
                                          # far above the metacarpal's palmar face (parts/thumb.py thumb_root)
    thumb_chimney_wall: float = 1.0       # wall round the chimney's mouth, across the axis
    cable_bend_d: float = 3.0             # a cable bend inside a printed part (the chimney's mouth, the root's bend into
                                          # the channel) has a radius of at least this many cable diameters
    thumb_trim_wall: float = 1.0          # the hub-plane trim meets the metacarpal's faces at theta_2t: each feather
                                          # edge is cut back square where thinner than this (>= the 0.8 mm printable wall)

    def with_(self, **changes) -> "PartParams":
        return replace(self, **changes)

    def check(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
                raise InputError(f"params.{f.name}", v, "must be a finite non-negative number")
        if self.digits_version not in DIGITS_VERSIONS or isinstance(self.digits_version, float):
            raise InputError("params.digits_version", self.digits_version, "must be 1 or 2")
        if not 0.05 <= self.base_joint_width_ratio <= 1.0:
            raise InputError("params.base_joint_width_ratio", self.base_joint_width_ratio,
                             "must be in 0.05..1 (the base joint is the thinner one)")
        if isinstance(self.base_joint_layers_off, bool) or self.base_joint_layers_off != int(self.base_joint_layers_off):
            raise InputError("params.base_joint_layers_off", self.base_joint_layers_off, "must be a whole number >= 0")
        if self.base_joint_width_ratio >= 1.0 and self.base_joint_layers_off == 0:
            raise InputError("params.base_joint_width_ratio", self.base_joint_width_ratio,
                             "with base_joint_layers_off 0, must be < 1 (the base joint is the thinner one)")
        if not 0.05 <= self.base_stiffness_ratio_target <= 1.0:
            raise InputError("params.base_stiffness_ratio_target", self.base_stiffness_ratio_target, "must be in 0.05..1")
        if not 0.1 <= self.servo_travel_use <= 1.0:
            raise InputError("params.servo_travel_use", self.servo_travel_use, "must be in 0.1..1")
        for name in ("finger_thickness", "thumb_thickness", "joint_gap", "finger_width_min"):
            if getattr(self, name) <= 0:
                raise InputError(f"params.{name}", getattr(self, name), "must be positive")
        if self.column_depth <= self.strip_mount_length:
            raise InputError("params.column_depth", self.column_depth,
                             f"must exceed params.strip_mount_length = {self.strip_mount_length:g}")
