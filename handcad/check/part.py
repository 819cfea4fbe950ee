"""Per-part checks: manifold, one body, genus, volume, bed fit, wall thickness, cable channels and fastener holes."""
from __future__ import annotations

import math

import numpy as np

from handcad.check.geometry import capsule
from handcad.check.limits import Limits
from handcad.check.model import PartGeom
from handcad.check.report import Report
from handcad.core.catalogue import load_hardware
from handcad.core.mesh import wall_probes, wall_sample_count
from handcad.core.partset import PRINTABLE
from handcad.design import kinematics as K

CABLE_CLEARANCE_MIN_MM = 0.3     # a cable channel is at least cable diameter + this


def _edge_defects(mesh) -> int:
    e = np.sort(np.asarray(mesh.edges), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return int(np.sum(counts != 2))


def components(mesh) -> int:
    import trimesh
    if len(mesh.faces) == 0:
        return 0
    comps = trimesh.graph.connected_components(mesh.face_adjacency, nodes=np.arange(len(mesh.faces)), min_len=1)
    return len(comps)


def n_samples(g: PartGeom, limits: Limits) -> int:
    return wall_sample_count(g.mesh_world.area, limits.wall_samples_per_mm2, limits.wall_samples_min,
                             limits.wall_samples_max)


def wall_thickness(g: PartGeom, limits: Limits) -> tuple[float, np.ndarray | None, float]:
    """Thinnest wall (mm) over sampled surface points outside thin zones, where, and its limit.

    Each sample casts a ray inward (against the face normal) up to a probe
    length; the first hit is the opposite surface. It counts as a wall only
    when the far face is within ``wall_antiparallel_deg`` of antiparallel:
    near a sharp edge (a wedge stop, a chamfer) the ray meets the other face
    of the edge at any small distance, which is an edge, not a thin wall.
    """
    mesh, man = g.mesh_world, g.manifold
    limit = float(g.meta.get("min_wall_mm", limits.flexure_min_wall_mm if g.family == "flexure" else limits.min_wall_mm))
    zones = [(np.asarray(z["box"], dtype=float), float(z["min_wall_mm"])) for z in g.meta.get("thin_zones", [])]
    probe = max(2.0, 2.5 * limit)
    pts, _, ts = wall_probes(mesh, man, n_samples(g, limits), probe, limits.wall_antiparallel_deg)
    best, where, best_margin, best_lim = probe, None, math.inf, limit
    for p, t in zip(pts, ts):
        lim = limit
        for box, zmin in zones:
            if np.all(p >= box[0]) and np.all(p <= box[1]):
                lim = zmin
        if t - lim < best_margin:          # the worst margin against the limit that applies there
            best, where, best_margin, best_lim = t, p, t - lim, lim
    return best, where, best_lim


def _cut_volume(g: PartGeom, path_points, radius) -> float:
    import manifold3d
    pts = np.asarray(path_points, dtype=float)
    segs = [capsule(pts[i], pts[i + 1], radius) for i in range(len(pts) - 1)]
    tool = manifold3d.Manifold.batch_boolean(segs, manifold3d.OpType.Add) if len(segs) > 1 else segs[0]
    return float((g.manifold ^ tool).volume())


def cable_diameter_mm(meta: dict) -> float | None:
    if "cable_diameter_mm" in meta:
        return float(meta["cable_diameter_mm"])
    try:
        return float(load_hardware().cable_diameter_mm)
    except Exception:  # noqa: BLE001 - without the hardware table the check says so
        return None


def derived_channels(g: PartGeom, design) -> list:
    """Cable channels of a finger shell from handcad.parts' meta when it gives no ``channels``.

    handcad.parts.finger runs the channel along the local finger Z axis in the
    palmar half: through link 1 from y = -base_moment_arm_mm at the base joint
    to y = -cable_moment_arm_mm at the distal joint, and in link 2 at
    y = -cable_moment_arm_mm from its joint at least to mid-length (it ends at
    the tip anchor). The probe is that line: a channel elsewhere (the arm the
    meta claims not built) leaves PLA in the cable's way.
    """
    m = g.meta
    need = ("finger", "link", "channel_diameter_mm", "cable_moment_arm_mm", "l1_mm", "l2_mm", "joint_gap_mm")
    if design is None or m.get("side") != "palmar" or not all(k in m for k in need):
        return []
    F = K.finger_base2world(design, m["finger"])
    l1, l2, gap, y = float(m["l1_mm"]), float(m["l2_mm"]), float(m["joint_gap_mm"]), -float(m["cable_moment_arm_mm"])
    if m["link"] == "link1":
        ends = [(-float(m.get("base_moment_arm_mm", -y)), gap / 2), (y, l1 - gap / 2)]
    else:
        ends = [(y, l1 + gap / 2), (y, l1 + l2 / 2)]
    pts = [(F @ np.array([0.0, yy, z, 1.0]))[:3].tolist() for yy, z in ends]
    cable = cable_diameter_mm(m)
    if cable is None:
        return []
    return [{"name": f"{m['finger']} {m['link']} cable", "points": pts, "diameter_mm": cable,
             "clearance_mm": CABLE_CLEARANCE_MIN_MM, "channel_mm": float(m["channel_diameter_mm"])}]


def part_checks(g: PartGeom, limits: Limits, design=None) -> Report:
    import manifold3d
    rep = Report()
    parts = (g.name,)
    mesh = g.mesh_world
    defects = _edge_defects(mesh)
    status = g.manifold.status()
    ok_man = status == manifold3d.Error.NoError and defects == 0 and not g.manifold.is_empty()
    rep.add("manifold", parts, ok_man, defects, 0, "open or over-shared edges",
            "" if ok_man else f"manifold3d status {status.name}")
    n_bodies = components(mesh)
    rep.add("one_body", parts, n_bodies == 1, n_bodies, 1, "bodies")
    if "genus" in g.meta and ok_man:
        genus = g.manifold.genus()
        rep.add("genus", parts, genus == int(g.meta["genus"]), genus, int(g.meta["genus"]), "handles")
    vol = g.manifold.volume() if ok_man else float(mesh.volume)
    rep.add("volume", parts, ok_man and vol > 0, vol, "> 0", "mm3")
    if g.material in PRINTABLE and g.mesh_print is not None:
        ext = np.asarray(g.mesh_print.extents, dtype=float)
        bx, by, bz = limits.bed_mm
        fits = ext[2] <= bz and ((ext[0] <= bx and ext[1] <= by) or (ext[0] <= by and ext[1] <= bx))
        rep.add("bed_fit", parts, bool(fits), ext.tolist(), list(limits.bed_mm), "mm")
        if ok_man:
            t, where, lim = wall_thickness(g, limits)
            note = (f">= {t:g} (probe length), {n_samples(g, limits)} samples" if where is None else
                    "at (" + ", ".join(f"{v:.1f}" for v in where) + ") world")
            rep.add("wall_thickness", parts, t >= lim - limits.tolerances.wall_mm, t, lim, "mm", note)
    if ok_man:
        for k, ch in enumerate(g.meta.get("channels") or derived_channels(g, design)):
            need = float(ch["diameter_mm"]) + float(ch.get("clearance_mm", 0.0))
            label = ch.get("name", f"channel{k}")
            if "channel_mm" in ch:
                have = float(ch["channel_mm"])
                rep.add("cable_channel", parts, have >= need, have, need, "mm",
                        f"{label}: channel diameter (meta) >= cable + clearance")
            if "points" in ch:
                cut = _cut_volume(g, ch["points"], need / 2.0)
                rep.add("cable_channel", parts, cut <= limits.tolerances.collision_mm3, cut,
                        limits.tolerances.collision_mm3, "mm3 cut", f"{label}: a {need:g} mm cable swept along it")
        for k, h in enumerate(g.meta.get("holes", [])):
            c, ax = np.asarray(h["center"], float), np.asarray(h["axis"], float)
            ax = ax / np.linalg.norm(ax)
            half = float(h["length_mm"]) / 2.0
            r = float(h["fastener_d_mm"]) / 2.0
            cut = _cut_volume(g, [c - half * ax, c + half * ax], r)
            rep.add("fastener_hole", parts, cut <= limits.tolerances.collision_mm3, cut, limits.tolerances.collision_mm3,
                    "mm3 cut", f"{h.get('name', f'hole{k}')}: {2 * r:g} mm fastener")
    return rep
