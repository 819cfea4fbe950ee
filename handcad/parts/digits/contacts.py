"""The v2 digits' intended contacts (pairs meant to touch or mate, with their clearance range in mm), from the
design's own fits (:class:`handcad.parts.digits.params.DigitParams`); every other pair must not meet
(:func:`handcad.check.mating.static_overlap`). A negative lower bound is an interference fit (the PET in the
dorsal half's pocket, ``strip_crush`` shallower than strip + PET: the clamp squeezes them)."""
from __future__ import annotations

from handcad.design.profile import FINGERS

FINGER_LINKS = ("link0", "link1", "link2")
THUMB_LINKS = ("link1", "link2")


def digit_contacts(names, dp, gaps: dict) -> dict[tuple[str, str], tuple[float, float]]:
    """Pairs among the v2 digits' parts present in ``names`` and with the palm: ``gaps`` {digit: {joint: gap}}
    (the parts' ``joint_gap_mm``); a finger's link 0 sits in its socket of ``palm_upper``, the thumb's hub on
    the abduction servo's horn."""
    out = {}

    def add(a, b, lo, hi):
        if a in names and b in names:
            out[tuple(sorted((a, b)))] = (float(lo), float(hi))

    halves = ("palmar", "dorsal")
    for d in (*FINGERS, "thumb"):
        if d not in gaps:
            continue
        thumb = d == "thumb"
        links = THUMB_LINKS if thumb else FINGER_LINKS
        joints = ["flexion"] if thumb else ["base", "distal"]
        strip, pet = f"{d}_flexure", f"{d}_pet"
        add(strip, pet, 0.0, 0.0)
        for k in links:
            pal, dor = f"{d}_{k}_palmar", f"{d}_{k}_dorsal"
            add(pal, dor, 0.0, 0.0)                                # the halves' mating faces
            add(strip, pal, 0.0, 0.0)                              # the palmar half clamps the strip ...
            add(strip, dor, 0.0, dp.strip_fit)                     # ... in the dorsal half's pocket
            add(pet, dor, -dp.strip_crush, 0.0)                    # the pocket's floor squeezes the PET
            if thumb:
                add(pet, pal, 0.0, dp.strip_fit)                   # the thumb's palmar rails beside the sandwich
        for (ka, kb), j in zip(zip(links, links[1:]), joints):    # across a flexure joint
            for ha in halves:
                for hb in halves:
                    add(f"{d}_{ka}_{ha}", f"{d}_{kb}_{hb}", 0.0, gaps[d][j])
        for k in links:
            add(f"{d}_{k}_pad", f"{d}_{k}_palmar", 0.0, 0.0)       # a pad on its link, pegs through the half ...
            add(f"{d}_{k}_pad", strip, 0.0, dp.peg_fit)            # ... their heads under the strip
        add(f"{d}_tension_block", f"{d}_link2_palmar", 0.0, dp.block_fit)          # the block in its slot ...
        if thumb:
            add(f"{d}_tension_block", f"{d}_link2_dorsal", 0.0, dp.block_fit)      # ... across the thumb's split
        for h in halves:
            add(f"{d}_tip_pad", f"{d}_link2_{h}", 0.0, dp.cap_fit)                  # the cap, snapped on the tip
            if not thumb:
                add(f"{d}_link0_{h}", "palm_upper", 0.0, dp.socket_clearance)      # link 0 in the palm's socket
    add("thumb_base", "thumb_link1_palmar", 0.0, 0.0)              # the metacarpal on the hub's face
    add("thumb_base", "servo_thumb_abduction", 0.0, 0.0)           # the hub on the horn
    return out
