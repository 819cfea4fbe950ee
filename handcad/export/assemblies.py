"""The assembly files: ``hand.glb`` (every part, coloured by material) and ``hand.step`` (byte-reproducible)."""
from __future__ import annotations

import re
from pathlib import Path

from handcad.core.catalogue import colour

STEP_TIMESTAMP = "1970-01-01T00:00:00"


def glb_bytes(meshes: dict, materials: dict) -> bytes:
    """A GLB of named meshes (node and geometry name = part name), in name order."""
    import trimesh

    scene = trimesh.Scene()
    for name in sorted(meshes):
        m = meshes[name].copy()
        m.visual = trimesh.visual.ColorVisuals(m, face_colors=colour(materials[name]).glb_rgba)
        scene.add_geometry(m, node_name=name, geom_name=name)
    return scene.export(file_type="glb")


def canonical_step(text: str) -> str:
    """STEP text whose bytes depend on the geometry alone: the header's time stamp fixed, each
    DATA record on one line (OCCT wraps records by width), and the assembly occurrence ids (a
    process-wide counter in OCCT's writer) renumbered from 1."""
    text = re.sub(r"(FILE_NAME\s*\(\s*'(?:[^']|'')*'\s*,\s*)'[^']*'", rf"\1'{STEP_TIMESTAMP}'", text, count=1)
    head, sep, data = text.partition("\nDATA;")
    data = re.sub(r"\n[ \t]+", "", data)
    counter = iter(range(1, 1 << 30))
    data = re.sub(r"(NEXT_ASSEMBLY_USAGE_OCCURRENCE\(\s*)'\d+'", lambda m: f"{m.group(1)}'{next(counter)}'", data)
    return head + sep + data


def write_step(path: Path, parts, design, assembly) -> None:
    import cadquery as cq

    assy = None
    if design.side != "right":             # the mirrored solids (the open pose's motions are the identity)
        from dataclasses import replace
        parts = [replace(p, shape=p.shape.mirror("YZ", (0, 0, 0))) for p in parts]
    if assembly is not None and hasattr(assembly, "to_cq_assembly"):
        assy = assembly.to_cq_assembly(parts, design)            # at the open pose
    if assy is None:
        assy = cq.Assembly(name="hand")
        for p in sorted(parts, key=lambda q: q.name):
            assy.add(p.shape, name=p.name)
    # OCCT writes colour styles in a hash-map order that changes between runs: no colours in the
    # STEP (hand.glb carries them), so the file is byte-reproducible.
    for _, sub in assy.traverse():
        sub.color = None
    tmp = path.with_suffix(".raw.step")
    assy.export(str(tmp), "STEP")
    text = tmp.read_text(encoding="utf-8", errors="surrogateescape")
    tmp.unlink()
    path.write_text(canonical_step(text), encoding="utf-8", errors="surrogateescape", newline="")
