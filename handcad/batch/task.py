"""What a worker does for one row: optimize, export into the row's folder, and return a small summary.

The task takes and returns plain dicts (they pickle; CadQuery shapes do not).
The folder is published by :func:`handcad.export.folder.export_set` (atomically:
a failing row leaves no folder and never touches another's) and carries
``batch.json``: the row's inputs, their SHA-256 and the summary figures. A re-run
skips a row whose folder is complete (every file as its manifest says) for the
same inputs (:func:`complete`).
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

INPUTS_FILE = "batch.json"
FIGURES = ("J", "d_max_obj_mm", "hand_mass_g", "cost_usd")


def inputs_sha256(inputs: dict) -> str:
    """The hash a folder records for the inputs it was made from (with the handcad version)."""
    from handcad import __version__
    text = json.dumps({"inputs": inputs, "handcad": __version__}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def complete(folder: Path, inputs: dict) -> dict | None:
    """The recorded figures when ``folder`` is a complete export made from ``inputs``, else None."""
    from handcad.check.run import check_files

    folder = Path(folder)
    try:
        doc = json.loads((folder / INPUTS_FILE).read_text(encoding="utf-8"))
        manifest = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("inputs_sha256") != inputs_sha256(inputs):
        return None
    if not isinstance(manifest, dict) or INPUTS_FILE not in manifest.get("files", {}):
        return None
    if not manifest.get("checks", {}).get("ok") or not check_files(folder, manifest).ok:
        return None
    figures = doc.get("summary", {})
    return {k: figures.get(k) for k in FIGURES}


def batch_writer(inputs: dict):
    """An export writer (after the BOM's) that puts ``batch.json`` into the folder, so the manifest hashes it."""
    from handcad.core.fileio import json_text

    def batch(folder, ctx) -> None:
        obj = ctx.design.objective or {}
        totals = ctx.extra.get("bom_totals", {})
        summary = {"J": obj.get("J"), "d_max_obj_mm": obj.get("d_max_obj_mm"),
                   "hand_mass_g": round(float(totals["hand_mass_g"]), 1) if "hand_mass_g" in totals else None,
                   "cost_usd": round(float(totals["cost_usd"]), 2) if "cost_usd" in totals else None}
        doc = {"schema": 1, "inputs": inputs, "inputs_sha256": inputs_sha256(inputs), "summary": summary}
        (folder / INPUTS_FILE).write_text(json_text(doc), encoding="utf-8")
        ctx.extra["batch_summary"] = summary
    return batch


def _peak_rss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0       # KiB on Linux


def run_row(inputs: dict, folder: str) -> dict:
    """Optimize and export one row into ``folder``; never raises for a row's own failure."""
    from handcad.core.errors import HandcadError, cut

    t0 = time.perf_counter()
    out = {"name": inputs["name"], "status": "failed", "reason": "", **{k: None for k in FIGURES}}
    try:
        from handcad.design.profile import from_measurements
        from handcad.export.buildable import export_first_buildable
        from handcad.export.writers import DEFAULT_WRITERS
        from handcad.optimize.run import optimize

        prof = from_measurements(inputs["hand_length_mm"], inputs["hand_breadth_mm"], name=inputs["name"])
        # the repair step: the first ranked design the layout takes and whose export passes every check
        optimize(prof, seed=inputs["seed"], budget_scale=inputs["budget_scale"], side=inputs.get("side", "right"),
                 accept=export_first_buildable(Path(folder), writers=DEFAULT_WRITERS + (batch_writer(inputs),)))
        figures = json.loads((Path(folder) / INPUTS_FILE).read_text(encoding="utf-8"))["summary"]
        out.update(status="ok", **{k: figures.get(k) for k in FIGURES})
    except HandcadError as err:
        out["reason"] = cut(" ".join(str(err).split()), 300)
    except Exception as err:             # a bug: this row fails, the others go on
        out["reason"] = cut(f"unexpected {type(err).__name__}: {' '.join(str(err).split())} (please report this)", 300)
    out.update(wall_s=round(time.perf_counter() - t0, 1), worker_pid=os.getpid(), peak_rss_mb=round(_peak_rss_mb()))
    return out
