"""Palm: finger columns, five servos (mounts, pulleys), cable routes, printable pieces, wrist flange.

Pieces: ``palm_upper`` (a lid plate carrying one column per finger: the
strip slot, the palmar wedge of the base joint and the cable channel) and
``palm_lower`` (an open box holding the servos, with the thumb notch and
the abduction servo at the thumb base). The pieces are bolted through
flange rims (``params.flange_margin`` wide). Layout "palm": the four cable
servos stand in two rows inside the palm (long axis vertical, shaft along
x, the cable leaving its pulley straight up into its finger column). If the
palm is too short for that (small profiles), layout "wrist_bay": the cable
servos move to a ``wrist_bay`` box below the palm, cables run up through
holes in the palm floor, each in its pulley's groove plane, and on through a
printed guide tube where the straight run would meet the abduction housing,
the thumb hub or the thumb's swept region (:mod:`handcad.parts.routing`).
The lowest piece carries the wrist flange.

Modules: :mod:`.plan` (what everything is built from: :class:`~.plan.PalmPlan`), :mod:`.layout` (the
servos' places), :mod:`.routes` (the cables), :mod:`.walls` (pockets against the walls), :mod:`.shell`
(the pieces and the servo parts), :mod:`.wires` (the servos' leads' exit into the wrist socket).
"""
from __future__ import annotations

from functools import partial

from handcad.parts import clearance as cl
from handcad.parts.palm.layout import plan_bay
from handcad.parts.palm.plan import plan_palm
from handcad.parts.palm.routes import bay_router, bay_routes, palm_routes
from handcad.parts.palm.shell import (bay_piece, cavity_tools, flange_screws, lower_piece, rim_stack, servo_parts,
                                      upper_piece, wall_boxes)
from handcad.parts.palm import wires as W
from handcad.parts.palm.walls import clear_walls, skin_tools, wall_planes, wall_slabs
from handcad.parts.part import Part


def build_palm(design, geoms, params, hw) -> list[Part]:
    """The palm's parts: servos, mounts and pulleys, palm_lower, palm_upper and (small hands) the wrist bay."""
    pp = plan_palm(design, geoms, params, hw)
    if pp.place is None:
        pp.place, pp.bay_b, pp.bay_holes, pp.bay_shift = plan_bay(pp.radii, hw, params, pp.foot, pp.z_bot, pp.ab,
                                                                  pp.r_notch, pp.r_hole, pp.r_tube, partial(bay_router, pp))
    parts, mount_tools = servo_parts(pp)
    # the thumb pockets, widened where their ends would meet a wall face at a feather angle
    planes = wall_planes([(pp.foot, pp.w), (pp.ab, pp.w)])
    pp.sweep_tools += cl.thumb_tools(clear_walls(pp.bands, planes, params.feather_angle_deg))
    tools, n_walls = cavity_tools(pp)
    routes = palm_routes(pp) if pp.layout == "palm" else bay_routes(pp)
    tools += routes.tools
    # no pocket ends within the printable wall of a wall face it does not cut: cut through there
    skin = skin_tools(pp.sweep_tools + tools[n_walls:], wall_slabs(wall_boxes(pp)),
                      params.pocket_skin + params.pocket_skin_margin)
    rim_xy, base_xy = flange_screws(pp)
    lower_exits, bay_exits = W.plan_exits(pp, routes, base_xy, parts)
    rim_st = rim_stack(pp)                    # the lid's screws: one stack for the rim's pilots and the lid's holes
    parts.append(lower_piece(pp, tools, routes, skin, rim_xy, base_xy, rim_st, lower_exits,
                             mount_tools.get("palm_lower", ())))
    parts.append(upper_piece(pp, rim_xy, rim_st))
    if pp.bay_b is not None:
        parts.append(bay_piece(pp, base_xy, bay_exits, mount_tools.get("wrist_bay", ())))
    return parts

