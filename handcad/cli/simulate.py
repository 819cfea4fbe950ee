"""``handcad simulate DIR [--side left] [--quick] [--model-only] [--thumb-lead S]``: the paper's grasp experiments (Section IV.A)
in simulation on the folder's MuJoCo model; results into DIR/performance.json. Imports nothing heavy at
module level."""
from __future__ import annotations


def register(subparsers) -> None:
    c = subparsers.add_parser("simulate", help="the paper's grasp experiments in MuJoCo on an export folder")
    c.add_argument("dir", metavar="DIR", help="an export folder (holds manifest.json)")
    from handcad.core.frames import SIDES
    c.add_argument("--side", choices=SIDES, default=None,
                   help="simulate this side: default the folder's own (its opt.json); the other side is the "
                        "mirror image x -> -x")
    c.add_argument("--quick", action="store_true", help="the short protocol (make test's): fewer bisection steps")
    c.add_argument("--model-only", action="store_true", help="write sim/hand.xml and check it compiles, no trials")
    c.add_argument("--objects", default=None, help="comma-separated Table IV object names (default: all)")
    from handcad.control.calibration_io import MAX_LEAD_S
    from handcad.core.options import number
    c.add_argument("--thumb-lead", type=number(0.0, MAX_LEAD_S, lo_open=False, unit="s"), default=None,
                   metavar="S", help="how long the thumb leads the fingers when the hand closes (default: "
                                     "grasps.toml's, the servo driver's 0.5 s; 0: thumb and fingers together)")
    c.set_defaults(func=cmd_simulate)


def cmd_simulate(args) -> int:
    import time
    from pathlib import Path

    from handcad.physics import model as PM
    from handcad.physics import simulate as SIM

    t0 = time.perf_counter()
    folder = Path(args.dir)
    if args.model_only:
        sm = PM.build(folder, args.side)
        exc = PM.excursions(sm)
        path = PM.write(sm, folder)
        SIM.refresh_manifest(folder)
        for name, e in sorted(exc.items()):
            print(f"{name:18s} excursion model {e['model_mm']:.3f} mm, calibration {e['calibration_mm']:.3f} mm "
                  f"({100 * e['error']:+.2f} %)")
        print(f"wrote {path} in {time.perf_counter() - t0:.1f} s")
        return 0
    objects = args.objects.split(",") if args.objects else None
    res, sm = SIM.run(folder, args.side, args.quick, objects, thumb_lead_s=args.thumb_lead)
    SIM.write_results(folder, res, sm)
    for line in report_lines(res):
        print(line)
    print(f"simulated {folder} ({res['side']} hand) in {time.perf_counter() - t0:.1f} s")
    return 0


def report_lines(res) -> list[str]:
    out = []
    def at(t):
        return "never" if t is None else f"{t:.3f} s"
    for f, v in res["flexion_order"].items():
        out.append(f"flexion order {f:7s} proximal half at {at(v['proximal_half_s'])}, distal tenth at "
                   f"{at(v['distal_tenth_s'])}: {'proximal first' if v['proximal_first'] else 'NOT proximal first'}")
    lc = res["largest_cylinder"]
    for k in ("unassisted", "assisted"):
        out.append(f"largest cylinder {k:10s} {lc[k].get('largest_mm')} mm (paper {lc['paper_mm'][k]:g} mm)")
    out.append(f"smallest object held {res['smallest_object']['smallest_mm']} mm")
    gap = res["smallest_object"].get("thumb_to_finger")
    if gap:
        out.append(f"  lateral preset: the thumb passes the {gap['finger']} (at share {gap['finger_share']:g}) "
                   f"{gap['least_gap_mm']:.2f} mm clear at {gap['at_thumb_flexion_deg']:g} deg of flexion"
                   + (" (a thinner card is never squeezed)" if gap["least_gap_mm"] > 0 else " (the finger stops it)"))
    for h in res["holding"]:
        how = (f"; slid {h['settle_mm']:.1f} mm when let go, held by {', '.join(h['touching']) or 'nothing'}"
               if "settle_mm" in h else "")
        out.append(f"holding {h['object']:16s} {h.get('held_mass_g')} g (paper {h['paper_weight_g']:g} g){how}"
                   + (" (the simulation diverged)" if h.get("diverged") else ""))
    for msg, n in res.get("mujoco_warnings", {}).items():
        out.append(f"MuJoCo warned {n}x: {msg}")
    return out
