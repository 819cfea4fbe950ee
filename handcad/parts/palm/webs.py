"""Thin webs: where the pockets of a palm piece (the fingers' and the thumb's swept regions, the skin columns,
the notch) leave a web of wall thinner than the printable skin between two of them, or a fin at a wall's
corner, it is cut away.

The rules of :mod:`.walls` keep each pocket's *end* off a wall face; two pockets can still meet at a shallow
angle and leave a fin between them (a 0.01 mm fin between a skin column and the thumb's band, a 0.1 mm fin in
the lid where a finger's sweep meets the thumb's). :func:`cut_thin_webs` finds them the way the wall check
does (rays inward from surface samples, the far face antiparallel: :func:`handcad.core.mesh.wall_probes`: the
check's own samples and a denser set), and for each takes sections across it (normal to the axis its normal is
most square to; ``WEB_PICKS`` can add "short": of the two most square axes, the one it runs out along sooner),
where the web is what a disc of the skin's diameter cannot reach (the section less its morphological opening).
That region, followed along the axis section by section while it lasts, is cut out as stepped prisms
``WEB_MARGIN_MM`` wider: at their sides the wall is at least the skin thick. ("short" clears a 2-micron skin on
large_adult seed 4 but sent another palm's search into 24 GB of memory: off until that is understood.) Round by round (new
samples on the cut piece) until no thin wall is found, or ``WEB_ROUNDS`` are spent; a cut that would drop
more than ``island_max`` of the piece, or leave a mesh that is not closed, is not made (the wall check then
refuses the set, as before); when a round's prisms together leave a mesh that is not closed, each is tried
on its own.
"""
from __future__ import annotations

import numpy as np

from handcad.core.tolerances import TOLERANCES

try:
    from OCP.Standard import Standard_Failure
    KERNEL_ERRORS: tuple = (ValueError, Standard_Failure)     # a boolean the CAD kernel fails on
except ImportError:        # pragma: no cover - without the kernel nothing here runs
    KERNEL_ERRORS = (ValueError,)

WEB_SAMPLES_PER_MM2 = 2.0     # surface samples looking for thin walls (the wall check takes 0.5 per mm2)
WEB_SAMPLES_MAX = 40000
WEB_WINDOW_MM = 4.0           # half-width of the section window round a thin spot
WEB_STEP_MM = 0.2             # the web is followed along its axis in sections this far apart
WEB_REACH_MM = 20.0           # ... at most this far either way
WEB_MARGIN_MM = 0.05          # the cut is this much wider than the web
WEB_ROUNDS = 4
WEB_PICKS = ("square",)     # the ways of choosing a web's cutting axis tried each round (see tools_for)
WEB_CHUNK = 5               # sections per prism
WEB_OVERLAP_MM = 0.01       # ... and neighbouring prisms overlap by this
WEB_GRID_MM = 0.01          # the prisms' outlines are snapped to this grid
WEB_NOISE_MM = 1e-3         # a section's thin region is opened by this first (numeric dust of the boolean)
WEB_SLACK = 1.25              # a web seen in a section is up to sqrt(3/2) = 1.22 x its thickness wide


def cut_thin_webs(shape, limit: float, skin: float, island_max: float, keep=()):
    """(shape, {"cuts": n, "removed_mm3": v}): every wall thinner than ``limit`` that is a web (see the module)
    cut away to ``skin``. A cut can leave a smaller web at its edge that the next round takes: of the rounds,
    the piece with the fewest thin samples (then the thickest thinnest wall) is returned. A piece a cut cuts
    off (a flange corner hanging on a web) is dropped if it is at most ``island_max`` and meets none of the
    ``keep`` boxes ([lo, hi]: what must stay, a screw's boss); else that cut is not made."""
    v0 = shape.Volume()
    try:
        return _cut_rounds(shape, v0, limit, skin, island_max, keep)
    except KERNEL_ERRORS:       # a kernel failure mid-way (a void bounding box): the piece as it was
        return shape, {"cuts": 0, "removed_mm3": 0.0}


def _cut_rounds(shape, v0, limit, skin, island_max, keep):
    """:func:`cut_thin_webs`'s rounds."""
    worst, cands = _probe(shape, limit, skin)
    best, cuts, n_cuts = (worst, shape), 0, 0
    for _ in range(WEB_ROUNDS):
        tried = []
        for tools in cands:         # each way of cutting this round's webs; the one leaving the least thin wall
            fixed, why = _cut_why(shape, tools, island_max, keep)
            n = len(tools)
            if fixed is None and why == "open" and len(tools) > 1:
                fixed, n = _cut_each(shape, tools, island_max, keep)
            if fixed is not None:
                w2, c2 = _probe(fixed, limit, skin)
                tried.append(((w2[0], -w2[1]), w2, c2, fixed, n))
        if not tried:
            break
        _, worst, cands, shape, n = min(tried, key=lambda t: t[0])
        n_cuts += n
        if (worst[0], -worst[1]) < (best[0][0], -best[0][1]):
            best, cuts = (worst, shape), n_cuts
        if worst[0] == 0:
            break
    shape = best[1]
    return shape, {"cuts": cuts, "removed_mm3": round(float(v0 - shape.Volume()), 3)}


def _probe(shape, limit, skin):
    """(worst, [tool sets]): the thin walls found and the ways (WEB_PICKS) of cutting them, repeats dropped."""
    worst, man, spots = thin_spots(shape, limit, skin)
    sets, seen = [], set()
    for pick in WEB_PICKS:
        tools, boxes = tools_for(man, spots, skin, pick) if spots else ([], [])
        key = tuple(tuple(np.round(np.concatenate(b), 6)) for b in boxes)
        if tools and key not in seen:
            seen.add(key)
            sets.append(tools)
    return worst, sets


def _cut(shape, tools, island_max, keep):
    """The piece with the tools cut away and the pieces they cut off dropped; None if the kernel fails, a piece
    cut off is too big or holds a ``keep`` box, or the result is not one closed mesh."""
    return _cut_why(shape, tools, island_max, keep)[0]


def _cut_why(shape, tools, island_max, keep):
    """(:func:`_cut`'s piece or None, why: "ok", "kernel", "islands" or "open")."""
    try:
        solids = sorted(shape.cut(*tools).clean().Solids(), key=lambda q: -q.Volume())
    except KERNEL_ERRORS:
        return None, "kernel"
    if not solids:
        return None, "kernel"
    fixed, islands = solids[0], solids[1:]
    if sum(q.Volume() for q in islands) > island_max or any(_meets(q, keep) for q in islands):
        return None, "islands"
    if not _closed(fixed):
        return None, "open"
    return fixed, "ok"


def _cut_each(shape, tools, island_max, keep):
    """(piece, cuts made) when the tools together leave a mesh that is not closed (one prism's cut leaves an
    open edge, say): each tool on its own, in turn, those that fail skipped (the next round's samples find what
    is left); (None, 0) if none cuts. Not when they would cut off too much or a boss: a part of them would
    only narrow the web that holds it."""
    n = 0
    for t in tools:
        fixed = _cut(shape, [t], island_max, keep)
        if fixed is not None:
            shape, n = fixed, n + 1
    return (shape, n) if n else (None, 0)


def _meets(solid, boxes) -> bool:
    bb = solid.BoundingBox()
    lo, hi = np.array([bb.xmin, bb.ymin, bb.zmin]), np.array([bb.xmax, bb.ymax, bb.zmax])
    return any(np.all(lo < np.asarray(b[1])) and np.all(np.asarray(b[0]) < hi) for b in boxes)


def _closed(shape) -> bool:
    """One closed mesh at the export's tolerance: every edge shared by exactly two triangles (the manifold check's
    rule), and a valid manifold."""
    import manifold3d

    from handcad.core.mesh import to_manifold
    from handcad.parts.tessellate import tessellate
    mesh = tessellate(shape)        # once: both tests on the same mesh
    return mesh.is_watertight and to_manifold(mesh).status() == manifold3d.Error.NoError


def thin_spots(shape, limit: float, skin: float):
    """((count, thinnest), the piece's manifold, [(point, normal)] of the walls thinner than ``limit``, thinnest
    first): the wall check's own samples (its count, seed 0: the same points on the same mesh) and a denser set."""
    from handcad.core.mesh import to_manifold, wall_probes, wall_sample_count
    from handcad.parts.tessellate import tessellate

    mesh = tessellate(shape)
    man = to_manifold(mesh)
    probe = max(2.0, 2.5 * skin)
    counts = (wall_sample_count(mesh.area), wall_sample_count(mesh.area, WEB_SAMPLES_PER_MM2, 1000, WEB_SAMPLES_MAX))
    got = [wall_probes(mesh, man, n, probe) for n in counts]
    pts, normals, ts = (np.concatenate([g[i] for g in got]) for i in range(3))
    thin = np.argsort(ts, kind="stable")[: int(np.sum(ts < limit))]
    return (len(thin), float(ts.min()) if len(ts) else probe), man, [(pts[i], normals[i]) for i in thin]


def tools_for(man, spots, skin: float, pick: str) -> tuple[list, list]:
    """(prisms, their world boxes) cutting the webs at the thin spots (one per web: a spot inside a prism made
    is skipped)."""
    tools, covered = [], []
    for p, nv in spots:
        if any(np.all(p >= lo - 0.1) and np.all(p <= hi + 0.1) for lo, hi in covered):
            continue
        # across the web: the axis most square to its normal ("square"), or of the two most square the one it
        # runs out along sooner ("short")
        axes = np.argsort(np.abs(nv), kind="stable")[: 1 if pick == "square" else 2]
        got = [g for a in axes if (g := _web_prism(man, p, int(a), skin)) is not None]
        if not got:
            continue
        tool, box = min(got, key=lambda g: float(np.prod(g[1][1] - g[1][0])))
        tools.append(tool)
        covered.append(box)
    return tools, covered


def _axes(a: int):
    """(u, v) of the section normal to axis a, and the 3 x 4 map world -> (u, v, a)."""
    u, v = [i for i in range(3) if i != a]
    perm = np.zeros((3, 4))
    perm[0, u], perm[1, v], perm[2, a] = 1.0, 1.0, 1.0
    return u, v, perm


def _square(c, half):
    import manifold3d
    return manifold3d.CrossSection.square((2 * half, 2 * half)).translate((float(c[0] - half), float(c[1] - half)))


def _thin_near(section, c, r, seed):
    """The part of ``section`` (a CrossSection) near c that a disc of radius r cannot reach and that meets
    ``seed`` (a CrossSection), or None."""
    import manifold3d
    win = section ^ _square(c, WEB_WINDOW_MM + 2 * r)
    opened = win.offset(-r, manifold3d.JoinType.Round).offset(r, manifold3d.JoinType.Round)
    thin = (win - opened) ^ _square(c, WEB_WINDOW_MM)
    noise = WEB_NOISE_MM           # numeric dust of the boolean
    thin = thin.offset(-noise, manifold3d.JoinType.Miter).offset(noise, manifold3d.JoinType.Miter)
    hit = [q for q in thin.decompose() if not (q ^ seed).is_empty()]
    return manifold3d.CrossSection.batch_boolean(hit, manifold3d.OpType.Add) if hit else None


def _web_prism(man, p, a, skin):
    """(prism, its world box) cutting the web at the thin spot p, along axis a; None if no web is seen (or the
    kernel cannot build the prism: an outline whose snapped hole does not close)."""
    try:
        return _web_prism_(man, p, a, skin)
    except KERNEL_ERRORS:
        return None


def _web_prism_(man, p, a, skin):
    """:func:`_web_prism`, unguarded.

    The web is followed section by section; every ``WEB_CHUNK`` sections make one prism of their union, so
    the cut follows a web whose section changes along the axis (a feather along a slanted face) in steps."""
    import manifold3d

    u, v, perm = _axes(a)
    m = man.transform(perm)
    r = WEB_SLACK * skin / 2
    c = np.array([p[u], p[v]])
    first = _thin_near(m.slice(float(p[a])), c, r, _square(c, 0.05))
    if first is None:
        return None
    secs = {0: first}
    ends = {}
    for sign in (-1, 1):
        prev, k = first, 0
        while abs(k) * WEB_STEP_MM < WEB_REACH_MM:
            nxt = _thin_near(m.slice(float(p[a]) + (k + sign) * WEB_STEP_MM), c, r,
                             prev.offset(WEB_STEP_MM, manifold3d.JoinType.Round))
            if nxt is None:
                break
            k += sign
            secs[k] = prev = nxt
        ends[sign] = _run_out(m, prev, float(p[a]) + k * WEB_STEP_MM, sign, skin)
    ks = sorted(secs)
    solids, lo, hi = [], np.full(3, np.inf), np.full(3, -np.inf)
    for i0 in range(0, len(ks), WEB_CHUNK):
        chunk = ks[i0:i0 + WEB_CHUNK]
        region = manifold3d.CrossSection.batch_boolean([secs[k] for k in chunk], manifold3d.OpType.Add)
        region = region.offset(WEB_MARGIN_MM, manifold3d.JoinType.Miter).simplify(TOLERANCES.skin_sheet_mm / 4)
        # neighbouring chunks overlap (prisms that only touch would leave their shared face in the cut)
        z0 = ends[-1] if i0 == 0 else float(p[a]) + (chunk[0] - 0.5) * WEB_STEP_MM - WEB_OVERLAP_MM
        z1 = ends[1] if chunk[-1] == ks[-1] else float(p[a]) + (chunk[-1] + 0.5) * WEB_STEP_MM + WEB_OVERLAP_MM
        solids += _prisms(region, u, v, a, z0, z1)
        b = region.bounds()
        lo, hi = np.minimum(lo, _world(u, v, a, b[0], b[1], z0)), np.maximum(hi, _world(u, v, a, b[2], b[3], z1))
    if not solids:
        return None
    try:        # one tool: no faces left between the chunks
        tool = solids[0] if len(solids) == 1 else solids[0].fuse(*solids[1:]).clean()
    except KERNEL_ERRORS:   # the kernel gave no shape (OCC's "Null TopoDS_Shape"): no cut from this side
        return None
    return tool, (lo, hi)


def _prisms(region, u, v, a, z0, z1) -> list:
    """CadQuery prisms of a CrossSection (in the (u, v) plane) from a = z0 to z1."""
    import cadquery as cq
    out = []
    for piece in region.decompose():
        # on a grid: the sections of one web agree where they should (no steps of a micron between chunks)
        rings = [_snap(q) for q in piece.to_polygons()]
        rings = sorted((q for q in rings if len(q) >= 3 and abs(_area(q)) > WEB_GRID_MM ** 2), key=lambda q: -abs(_area(q)))
        if not rings:
            continue
        wires = [cq.Wire.makePolygon([cq.Vector(*_world(u, v, a, x, y, z0)) for x, y in q], close=True) for q in rings]
        d = np.zeros(3)
        d[a] = z1 - z0
        out.append(cq.Solid.extrudeLinear(cq.Face.makeFromWires(wires[0], wires[1:]), cq.Vector(*d)))
    return out


def _run_out(m, region, h, sign, skin) -> float:
    """Where the cut along the axis ends, past the last section h that saw the web: one step on, or, where the
    piece's material over the web's footprint ends within ``skin`` beyond h (the web runs out at a face), a
    step past that face (else a lip thinner than the skin would stay between the cut and the face)."""
    import manifold3d
    foot = region.offset(WEB_MARGIN_MM, manifold3d.JoinType.Miter)
    k = 1
    while k * WEB_STEP_MM <= skin + WEB_STEP_MM:
        if (m.slice(h + sign * k * WEB_STEP_MM) ^ foot).area() < 1e-6:
            return h + sign * (k + 1) * WEB_STEP_MM
        k += 1
    return h + sign * WEB_STEP_MM


def _snap(ring) -> np.ndarray:
    """A ring's vertices on the WEB_GRID_MM grid, repeated ones dropped."""
    q = np.round(np.asarray(ring, float) / WEB_GRID_MM) * WEB_GRID_MM
    keep = np.any(q != np.roll(q, 1, axis=0), axis=1)
    return q[keep]


def _world(u, v, a, x, y, h):
    q = np.zeros(3)
    q[u], q[v], q[a] = x, y, h
    return q


def _area(r) -> float:
    return 0.5 * float(np.sum(r[:, 0] * np.roll(r[:, 1], -1) - np.roll(r[:, 0], -1) * r[:, 1]))
