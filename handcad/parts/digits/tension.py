"""The tip's records: the tension screw (from the tip into the block), the block held captive in its slot by
the screw, and the cap's snap over the tip."""
from __future__ import annotations

import numpy as np

from handcad.parts.digits import records as R
from handcad.parts.digits import stack as S
from handcad.parts.digits.layout import ScrewAt


def tension_screw(tip, ts, dp) -> ScrewAt:
    """The tension screw as a ScrewAt: the stack's figures at the slack end (least engagement) and at full
    tension (the tail's clearance to the end of its bore)."""
    bore_end = tip.tail_bore_z if tip.tail_bore_z is not None else tip.slot_z[0]
    st = S.Stack(ts.key, tip.screw_len, tip.L - tip.seat_z, tip.engagement_min, tip.tail_z - bore_end, 0.0,
                 tip.tip_wall, tip.L - bore_end, tip.L - tip.tail_z,
                 min(tip.engagement_min - dp.engagement_d * ts.d, tip.tip_wall - dp.head_wall_min))
    return ScrewAt("tension_screw", "link2", ts, np.array([0.0, tip.y_t, tip.seat_z]), np.array([0.0, 0.0, -1.0]),
                   st, ["link2_palmar"], "tension_block", step="tension")


def tension_records(digit, lay, T, names, dp, ts, body, palmar="link2_palmar", dorsal="link2_dorsal") -> list:
    tip = lay.tip
    sa = tension_screw(tip, ts, dp)
    sa.clearance = [palmar]
    rec = R.screw_record(T, f"{names['tension_block']}_screw", sa, names, body, f"tension_{digit}", dp,
                         {"floor_min_mm": 0.0, "travel_mm": round(tip.travel, 4), "rule": "nut",
                          "note": "the block is a travelling nut: the screw passes through it (its tail into the "
                                  "bore beyond); engagement at the slack end of the travel; tip clearance at full "
                                  "tension"})
    cage = [names[palmar], names["flexure"], names["tip_pad"]]
    cap = R.snap_record(T, names["tip_pad"], names["tip_pad"], [names[palmar], names[dorsal]], (0, 0, 1), dp.cap_ridge,
                        body, f"tension_{digit}", {"groove": R.wp(T, (0, 0, tip.groove_z))})
    blk = R.captive_record(f"{names['tension_block']}_slot", names["tension_block"], cage, body, f"tension_{digit}",
                           {"held_by": rec["id"], "slot": [R.wp(T, (0, 0, tip.slot_z[0])), R.wp(T, (0, 0, tip.slot_z[1]))]})
    return [rec, blk, cap]
