"""The files a part set carries beside its parts, each written by an export writer.

A writer is ``(folder, context) -> None`` (:class:`handcad.export.folder.ExportContext`);
:data:`DEFAULT_WRITERS` run in order before the manifest hashes the folder.
"""
from __future__ import annotations

import numpy as np

from handcad.core import mesh as M
from handcad.core import templates
from handcad.core.catalogue import colour
from handcad.core.frames import sided
from handcad.core.partset import is_deformable
from handcad.design.context import profile_of
from handcad.design.poses import Pose, body_transforms
from handcad.export import bom as B
from handcad.export import calibration as CAL
from handcad.export import checklist, guide, pictures, render

HAND_VIEWS = (20.0, -120.0)         # elevation, azimuth of hand.png: palm side, from the thumb's side
HAND_PNG_PX = (1400, 700)
THUMB_VIEW = (35.0, -50.0)
THUMB_PX = (160, 120)


def _hardware():
    from handcad.core.catalogue import load_hardware
    return load_hardware()


def part_stats(ctx) -> dict[str, dict]:
    return {n: {"volume_mm3": float(m.volume), "area_mm2": float(m.area)} for n, m in ctx.meshes.items()}


def calibration_writer(folder, ctx) -> None:
    doc = CAL.build(ctx.design, ctx.parts, _hardware())
    (folder / "calibration.json").write_text(CAL.dumps_calibration(doc), encoding="utf-8")
    ctx.extra["calibration"] = doc


def performance_writer(folder, ctx) -> None:
    """performance.json and performance.png: the force model (handcad.physics) on the set's own records."""
    from handcad.physics import performance as PF
    from handcad.physics.figures import hand_figures
    from handcad.physics.predict import predict
    hand = hand_figures(ctx.design, ctx.manifest["parts"], ctx.extra.get("calibration"), ctx.manifest.get("assembly"))
    pred = predict(hand)
    doc = PF.document(ctx.design.name, CAL.design_sha256(ctx.design), pred)
    (folder / "performance.json").write_text(PF.dumps(doc), encoding="utf-8")
    PF.plot_png(doc["prediction"], folder / "performance.png", ctx.design.name)
    ctx.extra["performance"] = doc
    ctx.extra["performance_lines"] = PF.summary_lines(doc)


def bom_writer(folder, ctx) -> None:
    slicer = ctx.extra.get("slicer")
    rows = B.build(ctx.parts, part_stats(ctx), _hardware(), CAL.tendon_lengths_mm(ctx.design, ctx.parts), slicer)
    (folder / "bom.csv").write_text(B.to_csv(rows), encoding="utf-8")
    paper = B.PAPER_FIGURES if ctx.design.name == "paper" else None
    (folder / "bom.md").write_text(B.to_markdown(rows, paper, ctx.extra.get("performance_lines")), encoding="utf-8")
    ctx.extra["bom_rows"] = rows
    ctx.extra["bom_totals"] = B.totals(rows)


def _posed_items(ctx, pose, bent: bool):
    T = body_transforms(ctx.design, pose)            # the right hand's frame; ctx.meshes are the files' (sided)
    items = []
    for p in ctx.parts:
        if bent and is_deformable(p):      # modelled straight: drawn only at the open pose
            continue
        m = M.transformed(ctx.meshes[p.name], sided(T.get(p.body, np.eye(4)), ctx.design.side))
        items.append((m, colour(p.material).render_rgb))
    return items


def sided_view(view, side: str):
    """A picture's (elevation, azimuth) for ``side``: a left hand is seen from the mirrored direction, so its
    picture is the right hand's mirror image."""
    elev, azim = view
    return (elev, 180.0 - azim) if side == "left" else (elev, azim)


def pictures_writer(folder, ctx) -> None:
    d = ctx.design
    pictures.workspaces_png(d, folder / "workspaces.png", profile_of(d))
    view = sided_view(HAND_VIEWS, d.side)
    png = render.render_png([(_posed_items(ctx, Pose.open(d), False), view),
                             (_posed_items(ctx, Pose.closed(d), True), view)],
                            size_px=HAND_PNG_PX, titles=[f"{d.name}, {d.side} hand: open", "closed (flexure strips not drawn)"])
    (folder / "hand.png").write_bytes(png)


def checklist_writer(folder, ctx) -> None:
    mats = templates.load("materials")
    entries = ctx.manifest["parts"]
    printed = [e for e in entries if e["material"] != "bought"]
    images = [([([(M.transformed(ctx.meshes[e["name"]], e["print_transform"]),
                   colour(e["material"]).render_rgb)], sided_view(THUMB_VIEW, ctx.design.side))], None)
              for e in printed]
    thumbs = dict(zip((e["name"] for e in printed), render.render_many(images, THUMB_PX)))
    rows = ctx.extra.get("bom_rows", [])
    bought = [{"item": r.item, "quantity": r.quantity, "source": f"{r.source} ({r.date})"}
              for r in rows if r.kind in ("bought", "cut")]
    checks = ctx.report.to_dict()["checks"]
    record = ctx.manifest.get("assembly")
    assembly_html = ""
    if isinstance(record, dict) and record.get("steps"):
        pictures = guide.step_pictures(record, ctx.meshes, {e["name"]: e["material"] for e in entries}, ctx.design.side)
        assembly_html = guide.render_section(record, rows, pictures, checks)
    text = checklist.render(f"{ctx.design.name}, {ctx.design.side} hand", checks, entries, mats, bought, thumbs, ctx.extra.get("slicer"),
                            ctx.extra.get("performance_lines"), assembly_html)
    (folder / "checklist.html").write_text(text, encoding="utf-8")


DEFAULT_WRITERS = (calibration_writer, performance_writer, bom_writer, pictures_writer, checklist_writer)
