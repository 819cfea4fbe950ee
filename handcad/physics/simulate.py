"""``handcad simulate``: the paper's Section IV.A in simulation, on the per-user MuJoCo model.

* flexion order: every finger closes freely (no object); the proximal joint must reach half its range
  before the distal reaches a tenth (the paper's Fig. 7e);
* the largest cylinder held, unassisted (standing on a table under gravity while the hand closes, the
  table taken away when it has closed) and assisted (held still until the hand has closed), by a scan of
  the protocol's diameter range and a bisection above the largest held, at the protocol's test mass;
* the smallest object held: a card of each protocol thickness in the lateral grasp;
* the largest mass held per Table IV object (assisted; geometric bisection over the mass range; the
  closing is simulated once per object and every mass starts from its end state).

The protocol's figures (tolerance, times, ranges, the gravity axis) are templates/grasp_tests.toml's.
Results go into performance.json ("simulation", beside the force model's "prediction"); the manifest's
hash of performance.json is refreshed so that ``handcad check`` still passes.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from handcad.check.integrity import sha256_file, with_hash
from handcad.check.limits import BASE_FIRST_FRACTION, DISTAL_LATER_FRACTION
from handcad.core import templates
from handcad.core.fileio import json_text, write_text_atomic
from handcad.physics import model as PM
from handcad.physics import performance as PF
from handcad.physics import trials as T
from handcad.physics.predict import table_iv
from handcad.physics.scene import Scene, lateral_gap, placement

QUICK = {"bisect_steps": 2, "mass_steps": 2, "hold_s": 0.3, "close_s": 0.9, "settle_s": 0.1, "cylinder_scan_mm": 40.0}


def protocol(quick: bool = False) -> dict:
    p = dict(templates.load("grasp_tests")["protocol"])
    return p | QUICK if quick else p


def _dims(obj, size):
    return [size, obj["length_mm"]] if obj["shape"] == "cylinder" else [size, obj["depth_mm"], obj["length_mm"]]


def _gravity(n, proto, side):
    g = np.asarray(proto["gravity_axis"], float) * (np.array([-1.0, 1, 1]) if side == "left" else 1.0)
    nn = np.asarray(n, float) * (np.array([-1.0, 1, 1]) if side == "left" else 1.0)
    g = g - (g @ nn) * nn
    return g if np.linalg.norm(g) > 1e-6 else np.array([0.0, 0.0, -1.0])


def trial(scenes, sm, obj, size, mass_g, assisted, proto) -> dict:
    sc = scenes[obj["shape"]]
    c, R, n = placement(sm.hand, obj, size)
    sc.set_object(_dims(obj, size), mass_g)
    sc.set_pose(c, R)
    g = _gravity(n, proto, sm.side)
    try:
        T.close(sc, T.Driver(sc, obj["grasp"], obj["digits"], proto), assisted, proto, g)
        h = T.hold(sc, T.Driver(sc, obj["grasp"], obj["digits"], proto), g, proto)
    except T.Diverged:
        return {"held": False, "diverged": True}         # not held: MuJoCo's reset would read as anything
    return {"held": bool(h.held), "moved_mm": float(min(h.moved_mm, 1e4)), **_where(h)}


def _where(h) -> dict:
    """Where a hold found the object: how far it slid when let go (mm, capped) and what touched it."""
    return {"settle_mm": float(min(h.settle_mm, 1e4)), "touching": h.touching}


def flexion_order(sm, scenes, proto) -> dict:
    """Fingers closing freely (nothing in reach), the servos moving as the calibration commands them: per
    finger, the time at which the proximal joint reaches half its range and the distal a tenth
    (``proximal_first``: the paper's Fig. 7e)."""
    import mujoco
    sc = scenes["cylinder"]
    sc.set_object([10.0, 10.0], 1.0)
    sc.set_pose([0.0, -400.0, 0.0], np.eye(3))                  # out of reach
    drv = T.Driver(sc, "medium_wrap", ["index", "middle", "ring", "pinky"], proto)
    m, d = sc.m, sc.d
    mujoco.mj_resetData(m, d)
    sc.set_pose([0.0, -400.0, 0.0], np.eye(3))
    drv.start(d)
    # (joint name, qpos address, fraction, angle it marks): looked up once, read every step
    marks = [(name, m.joint(name).qposadr[0], frac, lo + frac * (hi - lo))
             for name, (digit, joint, (lo, hi)) in sm.joints.items() if joint in ("base", "distal")
             for frac in ((BASE_FIRST_FRACTION,) if joint == "base" else (DISTAL_LATER_FRACTION,))]
    first, diverged = {}, False
    t_end = drv.end_s + float(proto["settle_s"])              # the slowest move ended, and a moment more
    while d.time < t_end and len(first) < len(marks):
        drv.apply(d, d.time)
        try:
            T.step(m, d)
        except T.Diverged:
            diverged = True
            break
        for name, adr, frac, q_mark in marks:
            if d.qpos[adr] >= q_mark and (name, frac) not in first:
                first[(name, frac)] = float(d.time)
    out = {}
    for f in ("index", "middle", "ring", "pinky"):
        tp, td = first.get((f"{f}_base", BASE_FIRST_FRACTION)), first.get((f"{f}_distal", DISTAL_LATER_FRACTION))
        out[f] = {"proximal_half_s": tp, "distal_tenth_s": td,
                  "proximal_first": tp is not None and (td is None or tp < td)}
        if diverged:
            out[f]["diverged"] = True
    return out


def largest_cylinder(sm, scenes, assisted, proto) -> dict:
    """The largest cylinder held: a scan of the protocol's range every ``cylinder_scan_mm`` (a power grasp
    need not hold the small ones: an unassisted 40 mm cylinder slips through the closing fingers), then a
    bisection between the largest held and the next size up."""
    obj = dict(table_iv()[0])
    lo, hi = (float(v) for v in proto["cylinder_range_mm"])
    held = lambda size: trial(scenes, sm, obj, size, proto["test_mass_g"], assisted, proto)["held"]
    step = float(proto["cylinder_scan_mm"])
    sizes = [float(v) for v in np.arange(lo, hi + 1e-9, step)]
    ok = [size for size in sizes if held(size)]
    if not ok:
        return {"largest_mm": None, "scan_mm": sizes, "held_mm": []}
    a = max(ok)
    b = min(a + step, hi)
    for _ in range(int(proto["bisect_steps"])):
        mid = 0.5 * (a + b)
        a, b = (mid, b) if held(mid) else (a, mid)
    return {"largest_mm": a, "resolution_mm": b - a, "held_mm": ok}


def smallest_object(sm, scenes, proto) -> dict:
    card = next(o for o in table_iv() if o["grasp"] == "lateral")
    held = {t: trial(scenes, sm, card, t, proto["test_mass_g"], True, proto)["held"] for t in proto["thin_sizes_mm"]}
    ok = [t for t, h in held.items() if h]
    return {"smallest_mm": min(ok) if ok else None, "by_thickness": held,
            "thumb_to_finger": lateral_gap(scenes["box"], card)}


def max_mass(sm, scenes, obj, proto) -> dict:
    sc = scenes[obj["shape"]]
    size = float(obj["size_mm"])
    c, R, n = placement(sm.hand, obj, size)
    sc.set_object(_dims(obj, size), proto["test_mass_g"])
    sc.set_pose(c, R)
    drv = T.Driver(sc, obj["grasp"], obj["digits"], proto)
    try:
        T.close(sc, drv, True, proto)
    except T.Diverged:
        return {"object": obj["name"], "held_mass_g": None, "diverged": True}
    closed = T.get_state(sc)
    g = _gravity(n, proto, sm.side)
    seen = {}                                    # mass -> its hold (the largest mass held reports its settle)

    def held(mass):
        T.set_state(sc, closed)
        sc.set_object(_dims(obj, size), mass)
        try:
            seen[mass] = T.hold(sc, drv, g, proto)
        except T.Diverged:
            return False
        return seen[mass].held

    def result(mass, **extra):
        h = seen.get(mass)
        return {"object": obj["name"], "held_mass_g": mass, **extra, **(_where(h) if h is not None else {})}
    lo, hi = (float(v) for v in proto["mass_range_g"])
    if not held(lo):
        return {"object": obj["name"], "held_mass_g": None, "below_g": lo}
    if held(hi):
        return result(hi, at_least=True)
    for _ in range(int(proto["mass_steps"])):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if held(mid) else (lo, mid)
    return result(lo, resolution_g=hi - lo)


def run(folder: Path, side: str | None = None, quick: bool = False, objects=None, hand=None,
        thumb_lead_s: float | None = None) -> dict:
    """The whole protocol on one folder; the results (not yet written). ``thumb_lead_s``: how long the thumb
    leads the fingers when the hand closes, instead of grasps.toml's (the protocol in the results records it)."""
    proto = protocol(quick)
    proto["thumb_lead_s"] = float(templates.load("grasps")["timing"]["thumb_lead_s"] if thumb_lead_s is None
                                  else thumb_lead_s)
    sm = PM.build(folder, side, hand)
    with T.Warnings() as warned:                 # MuJoCo's own warnings: counted here, not MUJOCO_LOG.TXT in the cwd
        scenes = {s: Scene(sm, s) for s in ("cylinder", "box")}
        objs = [o for o in table_iv() if objects is None or o["name"] in objects]
        exc = PM.excursions(sm, scenes["cylinder"].m)
        res = {"side": sm.side, "quick": quick, "protocol": proto, "excursion": exc,
               "flexion_order": flexion_order(sm, scenes, proto),
               "largest_cylinder": {"unassisted": largest_cylinder(sm, scenes, False, proto),
                                    "assisted": largest_cylinder(sm, scenes, True, proto),
                                    "paper_mm": {"unassisted": 107.0, "assisted": 128.0}},
               "smallest_object": smallest_object(sm, scenes, proto),
               "holding": [dict(max_mass(sm, scenes, o, proto), paper_weight_g=o["paper_weight_g"]) for o in objs],
               "model": {"bodies": int(scenes["cylinder"].m.nbody), "actuators": sorted(sm.actuators)}}
    res["mujoco_warnings"] = dict(sorted(warned.counts.items()))
    return res, sm


def write_results(folder: Path, results: dict, sm) -> None:
    """performance.json's "simulation" (the prediction kept), sim/hand.xml, the manifest's hash refreshed. The
    other side's mirror image (``--side``) goes beside its model, into sim/<side>/performance.json: the folder's
    own results stay the hand as built."""
    folder = Path(folder)
    PM.write(sm, folder)
    doc = PF.read(folder) or {}
    doc = PF.document(doc.get("design", {}).get("name", sm.hand.design.name), doc.get("design", {}).get("sha256", ""),
                      doc.get("prediction", {}), results)
    text = PF.dumps(doc)
    own = sm.side == sm.hand.design.side
    write_text_atomic(folder / "performance.json" if own else PM.sim_folder(sm, folder) / "performance.json", text)
    refresh_manifest(folder)


def refresh_manifest(folder: Path) -> None:
    """List the files simulate wrote (performance.json, sim/) in the manifest with their hashes, and refresh the
    manifest's own hash, so ``handcad check`` still passes on the folder."""
    man_path = folder / "manifest.json"
    man = json.loads(man_path.read_text(encoding="utf-8"))
    files = man.get("files", {})
    for path in [folder / "performance.json", *sorted((folder / "sim").rglob("*"))]:
        rel = path.relative_to(folder).as_posix()
        if path.is_file() and (rel in files or rel.startswith("sim/")):     # the model it wrote is listed too
            files[rel] = {"sha256": sha256_file(path), "bytes": path.stat().st_size}
    man["files"] = dict(sorted(files.items()))
    write_text_atomic(man_path, json_text(with_hash(man)))       # the manifest's own hash over the new list


def squeeze_force_n(folder: Path, obj_name: str = "box_96.3_large", hand=None, side: str | None = None) -> float:
    """Sum of the contact normal forces on a Table IV object held still while the hand closes on it (N):
    the simulated grip, for comparing servos and pulleys."""
    import mujoco
    proto = protocol(quick=True)
    sm = PM.build(folder, side, hand)
    obj = next(o for o in table_iv() if o["name"] == obj_name)
    sc = Scene(sm, obj["shape"])
    c, R, _ = placement(sm.hand, obj, float(obj["size_mm"]))
    sc.set_object(_dims(obj, float(obj["size_mm"])), proto["test_mass_g"])
    sc.set_pose(c, R)
    driver = T.Driver(sc, obj["grasp"], obj["digits"], proto)
    T.close(sc, driver, True, proto)
    # the mean over a window after the close (the object held still): one step's sum jumps as contacts come
    # and go, and did not order a weaker servo below a stronger one
    pin = sc.d.qpos[sc.qadr:sc.qadr + 7].copy()
    t_end, f6, sums = sc.d.time + SQUEEZE_WINDOW_S, np.zeros(6), []
    while sc.d.time < t_end:
        T.run_until(sc, driver, sc.d.time + sc.m.opt.timestep * 0.5, pin)
        total = 0.0
        for k in range(sc.d.ncon):
            con = sc.d.contact[k]
            if sc.geom in (con.geom1, con.geom2):
                mujoco.mj_contactForce(sc.m, sc.d, k, f6)
                total += abs(float(f6[0]))
        sums.append(total)
    return float(np.mean(sums))


SQUEEZE_WINDOW_S = 0.3     # the squeeze force is averaged over this much simulated time after the close
