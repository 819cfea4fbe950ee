"""The checklist's assembly section: the assembly record's steps (:mod:`handcad.parts.record`) in order, each
with an exploded picture rendered from the set's own meshes, the parts it adds, the bought items it uses (the
BOM's rows, by their ``key``; a screw size used in several steps is listed in each with its count, the counts
summing to the BOM's), what to do with each fastening, and the known gaps (open checks) that name its parts.

Pictures: the step's parts (its PLA parts orange, the others in their material's colour) moved apart along the
step's direction (a digit's halves, strip and sheet along its dorsal axis; a part that goes in from above along
its way in) beside the parts of the earlier steps it goes onto (pale blue) and those that go in with it (grey).
No CAD kernel: the meshes are the exported files'.
"""
from __future__ import annotations

import base64
import html
import math

import numpy as np

from handcad.core import mesh as M
from handcad.core.catalogue import colour
from handcad.core.frames import side_matrix
from handcad.design.profile import FINGERS

PICTURE_PX = (520, 360)
CONTEXT_RGB = (0.80, 0.85, 0.93)      # the parts a step goes onto
CARRIED_RGB = (0.62, 0.62, 0.62)      # earlier parts that go in with it
STEP_PLA_RGB = (0.95, 0.60, 0.22)     # the step's own printed PLA parts
SPREAD_MIN_MM = 6.0          # the least gap between exploded parts
SPREAD_FACTOR = 1.3          # x the largest part's extent along the step's direction
DIGITS = (*FINGERS, "thumb")

CSS = """
.step { break-inside: avoid; page-break-inside: avoid; border-top: 0.3mm solid #bbb; padding: 2mm 0; }
.step img { width: 86mm; float: right; margin: 0 0 2mm 3mm; border: 0.2mm solid #ddd; }
.step h3 { font-size: 11pt; margin: 0 0 1mm; } .step ul { margin: 1mm 0 1mm 5mm; padding: 0; }
.step .gap { color: #a00; } .clear { clear: both; }
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def digit_of_step(step: str) -> str | None:
    if step.startswith("thumb"):
        return "thumb"
    kind, _, rest = step.partition("_")
    return rest if kind in ("finger", "mount", "tension") and rest in DIGITS else None


def digit_axes(record: dict) -> dict:
    """{digit: (X, Y, Z)} world directions of each digit's frame at the open pose, from its flexure records."""
    out = {}
    for fx in record.get("flexures") or []:
        F = np.asarray(fx["frame"], float)
        out.setdefault(fx["digit"], (F[:3, 0], F[:3, 1], F[:3, 2]))
    return out


def plan_pictures(record: dict, side: str) -> list[dict]:
    """Per step with parts: {"id", "parts", "carried", "context", "direction", "mode", "spread", "view"}. Mode
    "spread": the parts apart on both sides of where they sit (a digit's halves, strip and sheet along its
    dorsal axis); "out": lifted out along ``direction`` (the way they go in), clear of the ``context`` (the parts
    they go onto, pale blue); ``carried``: parts of earlier steps that go in with them (a finger into its socket),
    ``spread``: the direction the step's own parts are also moved apart in (or None)."""
    S = side_matrix(side)[:3, :3]
    axes = {d: tuple(S @ v for v in vs) for d, vs in digit_axes(record).items()}
    done: dict[str, list] = {}
    up = np.array([0.0, 0.0, 1.0])
    out = []
    for st in record["steps"]:
        sid, parts = st["id"], list(st["parts"])
        d = digit_of_step(sid)
        group = d or "palm"
        ctx, carried, spread = list(done.get(group, [])), [], None
        if d is not None and d in axes:
            X, Y, Z = axes[d]
            mode, direction = ("out", Z) if sid.startswith(("mount_", "tension_")) else ("spread", Y)
            if sid.startswith("mount_"):           # link 0 clamps the finger's strip, then all goes into the socket
                carried, ctx, spread = ctx, [n for n in done.get("palm", []) if n == "palm_upper"], Y
            if sid == "thumb_hub":
                ctx = [n for n in done.get("palm", []) if n == "servo_thumb_abduction"]
                mode, direction = "out", Z
            eye = X + 0.6 * Y - 0.3 * Z
        else:
            mode, direction, eye = "out", up, S @ np.array([-0.5, -0.9, 0.7])
        if parts:
            eye = eye / np.linalg.norm(eye)
            view = (math.degrees(math.asin(float(np.clip(eye[2], -1, 1)))), math.degrees(math.atan2(eye[1], eye[0])))
            out.append({"id": sid, "parts": parts, "carried": carried, "context": ctx,
                        "direction": np.asarray(direction, float), "mode": mode, "spread": spread, "view": view})
        done.setdefault(group, []).extend(parts)
    return out


def _proj(mesh, u) -> np.ndarray:
    return np.asarray(mesh.vertices) @ u


def exploded_items(plan: dict, meshes: dict, materials: dict) -> list:
    """[(mesh, rgb)] of one step's picture (see :func:`plan_pictures`)."""
    u = plan["direction"] / np.linalg.norm(plan["direction"])
    parts = [n for n in plan["parts"] if n in meshes]
    moving = parts + [n for n in plan["carried"] if n in meshes]
    ctx = [n for n in plan["context"] if n in meshes]
    ext = max((float(np.ptp(_proj(meshes[n], u))) for n in parts), default=0.0)
    gap = max(SPREAD_MIN_MM, SPREAD_FACTOR * ext) if plan["mode"] == "spread" else max(2 * SPREAD_MIN_MM, 0.5 * ext)
    centre = {n: float(_proj(meshes[n], u).mean()) for n in parts}
    order = sorted(parts, key=lambda n: (centre[n], n))
    if plan["mode"] == "spread":
        shift = {n: (k - (len(order) - 1) / 2) * gap for k, n in enumerate(order)}
    else:
        base = 0.0
        if ctx:
            top = max(float(_proj(meshes[n], u).max()) for n in ctx)
            low = min(float(_proj(meshes[n], u).min()) for n in moving)
            base = max(0.0, top - low)
        step = 0.0 if plan["carried"] else gap
        shift = {n: base + gap + k * step for k, n in enumerate(order)}
        shift.update({n: base + gap for n in plan["carried"]})
    apart = {}                     # the step's own parts also moved apart across the way in, each to its side
    if plan["spread"] is not None:
        v = plan["spread"] / np.linalg.norm(plan["spread"])
        across = {n: float(_proj(meshes[n], v).mean()) for n in parts}
        mid = float(np.mean(list(across.values())))
        apart = {n: v * np.sign(across[n] - mid) * SPREAD_MIN_MM for n in parts}
    items = [(meshes[n], CONTEXT_RGB) for n in ctx]
    for n in moving:
        T = np.eye(4)
        T[:3, 3] = u * shift.get(n, 0.0) + apart.get(n, 0.0)
        rgb = CARRIED_RGB if n in plan["carried"] else step_rgb(materials.get(n, "pla"))
        items.append((M.transformed(meshes[n], T), rgb))
    return items


def step_rgb(mat: str):
    """A step's own parts: PLA in the highlight colour, the others in their material's."""
    return STEP_PLA_RGB if mat == "pla" else colour(mat).render_rgb


def step_pictures(record: dict, meshes: dict, materials: dict, side: str) -> dict[str, bytes]:
    """{step id: PNG bytes} of every step with parts, drawn in one off-screen window."""
    from handcad.export import render
    plans = plan_pictures(record, side)
    images = [([(exploded_items(p, meshes, materials), p["view"])], None) for p in plans]
    return dict(zip((p["id"] for p in plans), render.render_many(images, PICTURE_PX)))


def _screw_line(f: dict) -> str:
    s = f["screw"]
    through = ", ".join(s["clearance"])
    into = f"the horn of {s['into']}" if s.get("rule") == "horn" else s["into"]
    return (f"M{s['d_mm']:g} x {s['length_mm']:g} mm ({f['id']}) through {through} into {into}"
            + (f", head in a {s['recess_mm']:g} mm counterbore" if s.get("recess_mm") else ""))


def fastening_line(f: dict) -> str:
    """What the builder does for one fastening record."""
    k = f["kind"]
    if k == "screw":
        return "screw " + _screw_line(f)
    if k == "snap":
        s = f["snap"]
        return f"snap {s['part']} onto {', '.join(s['host'])} (it catches by {s['min_overlap_mm']:g} mm)"
    if k == "captive":
        c = f["captive"]
        held = f"; {c['held_by']} holds it" if c.get("held_by") else ""
        return f"slide {c['part']} into its slot in {', '.join(c['cage'])}{held}"
    if k == "pin":
        owner = (f.get("pin") or {}).get("owner", f["joins"][0])
        return f"locate the halves on {owner}'s printed pin ({f['id']}) through {', '.join(j for j in f['joins'] if j != owner)}"
    if k == "horn":
        return f"screw {f['joins'][1]} onto the horn of {f['joins'][0]} (the horn's centre screw and the pulley's screws)"
    if k == "bag":
        return f"screw {f['joins'][0]} into {f['joins'][1]} with the two tab screws of its bag"
    return f"{k}: {', '.join(f['joins'])}"


def _tendons(record: dict) -> list[dict]:
    return list(record.get("tendons") or [])


BENCH = ("on the bench first: plug the servo into its Maestro channel (calibration.json names it), power it and "
         "command its open position (calibration.json's open pulse) before the horn goes on, so that the horn, the "
         "pulley and the hub go on at the angle the calibration assumes")


def servo_lines(record: dict, st: dict, fs: list) -> list[str]:
    """A servo's step: the bench set-up, the servo into its mount, the mount into the palm, the lead out, then the
    line knotted into the pulley's anchor before the pulley goes on its horn."""
    by_kind = {k: [f for f in fs if f["kind"] == k] for k in ("bag", "horn", "screw")}
    servo = next((n for n in st["parts"] if n.startswith("servo_") and not n.startswith("servo_mount_")), None)
    mount = next((n for n in st["parts"] if n.startswith("servo_mount_")), None)
    out = [BENCH] + [fastening_line(f) for f in by_kind["bag"]]
    walls = [f for f in by_kind["screw"] if f["screw"]["into"] == mount]
    if mount:
        holder = walls[0]["screw"]["clearance"][0] if walls else "palm_lower"
        out.append(f"set {mount} (with its servo) into {holder} against its wall, the servo's shaft as the picture "
                   "shows, its bosses' holes on the wall's holes" + ("" if walls else
                   "; nothing screws this mount to its wall: bond it there (cyanoacrylate on PLA)"))
        out += [fastening_line(f) + ", from outside the hand" for f in walls]
    if servo:
        out.append(f"pass {servo}'s lead, plug first, to the palm's wire exit now, before the next servo covers the floor")
    here = [t for t in _tendons(record) if (t.get("anchor_pulley") or {}).get("part") in st["parts"]]
    if len(here) == 1:
        t, ap = here[0], here[0]["anchor_pulley"]
        out.append(f"before {ap['part']} goes on: cut the {t['id']} tendon's line (the BOM gives its length), thread "
                   f"its end from the groove through the {ap['d_mm']:g} mm anchor hole and up the knot bore, tie a "
                   "stopper knot and pull it into the bore; wind the line once round the groove in the direction "
                   "the servo turns to close, its free end out")
    elif here:
        ap, ids = here[0]["anchor_pulley"], " and ".join(t["id"] for t in here)
        out.append(f"before {ap['part']} goes on: the {ids} lines share it: cut one line as long as both (the BOM's "
                   f"two lengths), pull a bight at its middle through the {ap['d_mm']:g} mm anchor hole into the knot "
                   "bore, tie an overhand knot on the bight there and pull it home; wind both tails once round the "
                   "groove in the direction the servo turns to close, their free ends out")
    out += [fastening_line(f) for f in by_kind["horn"] + [f for f in by_kind["screw"] if f not in walls]]
    return out


def threading_lines(record: dict, st: dict) -> list[str]:
    """Where a line must pass before a part closes over its path: up through the lid's bores (the lid's step), up
    link 0 and the finger's channel (the finger into its socket), up the thumb's axis and channel (its halves)."""
    sid = st["id"]
    if sid == "lid":
        fingers = [t["id"] for t in _tendons(record) if t["id"] != "thumb"]
        return [f"before the lid goes down: feed the free ends of the {', '.join(fingers)} lines up through the "
                "lid's cable bores under their fingers' sockets"]
    if sid.startswith("mount_"):
        d = sid[len("mount_"):]
        return [f"before link 0 goes into its socket: thread the {d} line from under the socket up link 0's mouth and "
                "along the finger's channel to the tip, then slide the finger's link 0 halves down into palm_upper's "
                "socket"]
    if sid == "thumb":
        return ["before the metacarpal's halves close: thread the thumb line up the abduction axis through the hub, "
                "into the metacarpal's mouth and along its channel to the tip"]
    return []


def tension_lines(record: dict, digit: str, fs: list) -> list[str]:
    """A tendon's last step: the knot at the tip with the block at its slack end, the block into its slot on its
    screw, the tension set, the cap over it."""
    t = next((t for t in _tendons(record) if t["id"] == digit), None)
    if t is None:
        return [fastening_line(f) for f in fs]
    out = []
    at, ten = t.get("anchor_tip"), t.get("tensioner")
    if at:
        out.append(f"with the digit straight and the line just taut, lay it in the groove of {at['part']} (the block at "
                   f"its slack end, farthest from the tip) and tie a {at.get('knot', 'stopper knot')}")
    rank = {"captive": 0, "snap": 3}
    ordered = sorted(fs, key=lambda f: rank.get(f["kind"], 1))
    out += [fastening_line(f) for f in ordered if rank.get(f["kind"], 1) < 3]
    if ten:
        out.append(f"tension: with the servo at its open position, turn {ten.get('screw', 'the tension screw')} to draw "
                   f"{ten['part']} towards the tip ({ten['travel_mm']:g} mm of travel for the {ten['need_mm']:g} mm the "
                   "line needs) until the digit just starts to close, then back half a turn")
    snaps = [f for f in ordered if rank.get(f["kind"], 1) >= 3]
    out += [fastening_line(f) for f in snaps]
    if snaps:
        out.append("the cap covers the tension screw: to re-tension later, pull the cap off first")
    return out


def step_lines(record: dict, st: dict, fast: dict) -> list[str]:
    """What to do in a step, in the order the hands take it."""
    fs = [fast[fid] for fid in st.get("fastenings") or [] if fid in fast]
    sid = st["id"]
    if sid.startswith("servo_"):
        return servo_lines(record, st, fs)
    if sid.startswith("tension_"):
        return tension_lines(record, sid[len("tension_"):], fs)
    return threading_lines(record, st) + [fastening_line(f) for f in fs] + ([WIRING] if sid == "wiring" else [])


WIRING = ("Screw the palm's base plate to the wrist socket (its screws are listed above); the Maestro "
          "and the supply sit in the wrist socket; the servos' leads leave the palm through its wire exit, plugs "
          "first; plug each lead into its channel (calibration.json names them)")


def render_section(record: dict, bom_rows: list, pictures: dict[str, bytes], checks: list[dict]) -> str:
    """The HTML of the assembly section (its CSS in :data:`CSS`)."""
    rows = {getattr(r, "key", ""): r for r in bom_rows}
    fast = {f["id"]: f for f in record.get("fastenings") or []}
    gaps = [c for c in checks if not c.get("ok") and c.get("gap")]
    out = ["<h2>Assembly</h2>", "<p class='small'>Every part goes in at one step; the pictures show the step's parts "
           "moved apart (its printed PLA parts orange), the parts it goes onto pale blue, earlier parts that go in "
           "with it grey. Screws are counted per step (a size used in several steps "
           "is bought once, in the BOM's total).</p>"]
    told = {}
    for i, st in enumerate(record["steps"], 1):
        out.append(f"<div class='step' data-step='{_e(st['id'])}'>")
        png = pictures.get(st["id"])
        if png:
            out.append(f"<img alt='step {i}: {_e(st['id'])}' src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'>")
        out.append(f"<h3>{i}. {_e(st['title'])}</h3>")
        if st["parts"]:
            out.append("<p class='small'>Parts: " + ", ".join(f"<span data-step-part='{_e(n)}'>{_e(n)}</span>"
                                                          for n in st["parts"]) + "</p>")
        bought = []
        for b in st.get("bought") or []:
            r = rows.get(b["item"])
            name = r.item if r is not None else b["item"]
            bought.append(f"<li data-bought='{_e(b['item'])}' data-qty='{b['quantity']:g}'>{_e(name)} x {b['quantity']:g}</li>")
        if bought:
            out.append("<p class='small'>Uses:</p><ul class='small'>" + "".join(bought) + "</ul>")
        lines = step_lines(record, st, fast)
        if lines:
            out.append("<ul>" + "".join(f"<li>{_e(x)}</li>" for x in lines) + "</ul>")
        names = set(st["parts"])
        for g in gaps:
            here = [n for n in g.get("parts") or [] if n in names]
            if here:
                key = (g["name"], tuple(g.get("parts") or []))
                why = _e(g["gap"]) if key not in told else f"see step {told[key]}"
                told.setdefault(key, i)
                out.append(f"<p class='small gap'>Open check {_e(g['name'])} ({_e(', '.join(here))}): {why}</p>")
        out.append("<div class='clear'></div></div>")
    return "\n".join(out)
