"""How the parts hold together (the assembly record's fastenings, steps and slots; world, open pose).

``assembly_names``
    every part the record names is a part of the set.
``assembly_steps``
    every part of the set is mounted in exactly one step.
``captive``
    the part, swept straight out of its cage's box along each of +-x, +-y, +-z (in steps of its own extent
    along that axis, so the copies cover the path), cuts a cage part on the way in every direction; figure:
    the free directions (limit 0).
``snap`` / ``snap_rest``
    the snap part pulled along ``pull`` by ``min_overlap_mm`` overlaps a host (an interlock: volume >
    the collision tolerance); at rest it overlaps none beyond the tolerance (it fits).
``fit_clearance``
    per slot: the side gap between part and host, measured across the insert direction (rays along the
    outward normals of the part's faces within :data:`~handcad.check.limits.FIT_SIDE_COS` of parallel to
    ``insert``; stops along the insert direction may touch), in the printer's fit range
    (templates/printers.toml ``fits``; else the record's min/max), and no overlap.
``retention``
    a graph over every part, one edge set per fastening whose own checks pass (a screw joins its clearance
    parts and its ``into``; a snap its part and hosts; a horn its ``joins``; a captive part is held by its
    cage once every cage part is held): every part reachable from a root. Figure: unreached parts (limit 0). A part that no fastening names
    at all is named on its own row: held by nothing (glue or friction only).
"""
from __future__ import annotations

import numpy as np

from handcad.check.probe import Local, box_of, cut_volume, cylinder, union
from handcad.check.report import Report

CAPTIVE_SUBSTEPS = 4        # a captive part moves out in steps of this fraction of its extent
AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}


def fastened_parts(f) -> tuple:
    """The parts a fastening holds together (the retention graph's edges join them)."""
    if f.kind == "screw":
        return (*f.screw.clearance, f.screw.into)
    if f.kind == "snap":
        return (f.snap["part"], *f.snap["host"])
    if f.kind == "captive":
        return (f.captive["part"], *f.captive["cage"])
    return tuple(f.joins)


def named_parts(assembly) -> set:
    names = set(assembly.roots)
    for st in assembly.steps:
        names.update(st.parts)
    for f in assembly.fastenings:
        names.update(f.joins)
        names.update(fastened_parts(f))
    for s in assembly.slots:
        names.update((s.part, s.host))
    return names


def name_checks(model, assembly) -> tuple[Report, set]:
    rep = Report()
    unknown = sorted(n for n in named_parts(assembly) if n not in model.parts)
    rep.add("assembly_names", tuple(unknown), not unknown, len(unknown), 0, "unknown parts",
            "parts the record names that the set does not hold" if unknown else "every named part is in the set")
    return rep, set(unknown)


def step_checks(model, assembly) -> Report:
    rep = Report()
    count = {}
    for st in assembly.steps:
        for p in st.parts:
            count[p] = count.get(p, 0) + 1
    missing = sorted(n for n in model.parts if n not in count)
    twice = sorted(n for n, c in count.items() if c > 1)
    bad = missing + twice
    note = "; ".join(x for x in (f"in no step: {', '.join(missing)}" if missing else "",
                                 f"in several: {', '.join(twice)}" if twice else "") if x)
    rep.add("assembly_steps", tuple(bad), not bad, len(bad), 0, "parts",
            note or f"{len(model.parts)} parts in {len(assembly.steps)} steps, each once")
    return rep


def captive_check(f, model, limits, held_by=None) -> Report:
    """The part cannot leave its cage along any axis direction; ``held_by``: the record's screw through it (its
    shank, d from the seat to the tip, is part of the cage: a block on its tension screw)."""
    rep, c = Report(), f.captive
    part = model.parts[c["part"]].manifold
    cage = union([model.parts[n].manifold for n in c["cage"]]
                 + ([cylinder(held_by.seat, held_by.tip, held_by.d / 2)] if held_by is not None else []))
    plo, phi = (np.array(v) for v in (part.bounding_box()[:3], part.bounding_box()[3:]))
    clo, chi = (np.array(v) for v in (cage.bounding_box()[:3], cage.bounding_box()[3:]))
    ext = phi - plo
    tol = limits.tolerances.collision_mm3
    free = []
    for label, d in AXES.items():
        d = np.array(d, float)
        k = int(np.argmax(np.abs(d)))
        clear = (chi[k] - plo[k]) if d[k] > 0 else (phi[k] - clo[k])   # travel until past the cage's box
        n = int(min(max(np.ceil(clear / max(ext[k], 1e-3)), 1), limits.captive_steps_max))
        # in quarter steps of its extent: a screw through the part (inside its own extent) stops it too
        path = union([part.translate(tuple(d * ext[k] * (i + 1) / CAPTIVE_SUBSTEPS)) for i in range(n * CAPTIVE_SUBSTEPS)])
        if cut_volume(path, cage) <= tol:
            free.append(label)
    rep.add("captive", (f.id, c["part"]), not free, len(free), 0, "free directions",
            f"in {', '.join(c['cage'])}" + (f" on its screw {c['held_by']}" if held_by is not None else "")
            + (f": comes out along {', '.join(free)}" if free else ""))
    return rep


def snap_check(f, model, limits) -> Report:
    rep, s = Report(), f.snap
    part = model.parts[s["part"]].manifold
    host = union([model.parts[n].manifold for n in s["host"]])
    tol = limits.tolerances.collision_mm3
    pulled = cut_volume(part.translate(tuple(s["pull"] * s["min_overlap_mm"])), host)
    rest = cut_volume(part, host)
    rep.add("snap", (f.id, s["part"]), pulled > tol, pulled, f"> {tol:g}", "mm3",
            f"pulled {s['min_overlap_mm']:g} mm along {np.round(s['pull'], 3).tolist()}: "
            + ("it catches on " if pulled > tol else "nothing holds it in ") + ", ".join(s["host"]))
    rep.add("snap_rest", (f.id, s["part"]), rest <= tol, rest, tol, "mm3", "overlap at rest")
    return rep


def fit_range(slot, printer: dict) -> tuple[float, float, str]:
    fits = (printer or {}).get("fits") or {}
    if slot.fit in fits:
        lo, hi = fits[slot.fit]["min_mm"], fits[slot.fit]["max_mm"]
        return float(lo), float(hi), f"{slot.fit} fit of printer {printer.get('name', '?')}"
    return slot.min_mm, slot.max_mm, f"{slot.fit or 'unnamed'} fit (record)"


def side_gap(part_g, host_man, insert, search: float, limits) -> float | None:
    """The smallest gap from the part's side faces to the host along their outward normals; None: no host."""
    import trimesh
    mesh = part_g.mesh_world
    n = int(np.clip(mesh.area * 2.0, 400, 3000))
    pts, fi = trimesh.sample.sample_surface(mesh, n, seed=0)
    nrm = mesh.face_normals[fi]
    keep = np.abs(nrm @ insert) <= limits.fit_side_cos
    pts, nrm = pts[keep], nrm[keep]
    if not len(pts):
        return None
    lo, hi = box_of(mesh.bounds, search + 1.0)
    local = Local(host_man, lo, hi)
    best = None
    for p, v in zip(pts, nrm):
        h = local.hits(p - 1e-3 * v, v, search + 1e-3)
        if not h:
            continue
        t, c = h[0]
        gap = t - 1e-3 if c < 0 else -(t - 1e-3)      # leaving the host first: the part is inside it
        best = gap if best is None else min(best, gap)
    return best


def fit_check(slot, model, limits) -> Report:
    rep = Report()
    lo, hi, source = fit_range(slot, model.printer)
    part, host = model.parts[slot.part], model.parts[slot.host]
    tol = limits.tolerances
    over = cut_volume(part.manifold, host.manifold)
    gap = side_gap(part, host.manifold, slot.insert, hi + 1.0, limits)
    who = (slot.id, slot.part, slot.host)
    if gap is None:
        rep.add("fit_clearance", who, False, None, [lo, hi], "mm", f"no host wall within {hi + 1:g} mm of the sides")
        return rep
    ok = over <= tol.collision_mm3 and lo - tol.contact_mm <= gap <= hi + tol.contact_mm
    rep.add("fit_clearance", who, ok, gap, [lo, hi], "mm",
            f"side gap across the insert direction; {source}" + (f"; overlap {over:.2f} mm3" if over > 0 else ""))
    return rep


def retention(model, assembly, passed: dict) -> Report:
    """The retention graph; ``passed`` fastening id -> its own checks passed. Screws, snaps and horns join
    their parts both ways; a captive part is held once every part of its cage is."""
    rep = Report()
    nodes = set(model.parts)
    adj = {n: set() for n in nodes}
    cages = []
    named, edges = set(), 0
    for f in assembly.fastenings:
        ps = [p for p in fastened_parts(f) if p in nodes]
        named.update(ps)
        if not passed.get(f.id, False) or not ps:
            continue
        if f.kind == "captive":
            cages.append((ps[0], set(ps[1:])))
            edges += len(ps) - 1
            continue
        for a in ps[1:]:
            adj[ps[0]].add(a)
            adj[a].add(ps[0])
            edges += 1
    seen, todo = set(), [r for r in assembly.roots if r in nodes]
    while todo:
        n = todo.pop()
        if n not in seen:
            seen.add(n)
            todo.extend(adj[n] - seen)
        if not todo:
            todo = [p for p, cage in cages if p not in seen and cage <= seen]
    unreached = sorted(nodes - seen)
    failing = sorted(i for i, ok in passed.items() if not ok)
    rep.add("retention", tuple(unreached), not unreached, len(unreached), 0, "unreached parts",
            f"{len(nodes)} parts, {edges} edges from {sum(passed.values())} holding fastenings, roots "
            f"{', '.join(assembly.roots)}" + (f"; failing fastenings: {', '.join(failing)}" if failing else ""))
    for n in sorted(nodes - named - set(assembly.roots)):
        rep.add("retention", (n,), False, None, "a fastening", "", "held by nothing: glue or friction only")
    return rep
