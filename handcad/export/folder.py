"""Write a verified part set: STLs, PET outlines, STEP and GLB assemblies, and a manifest.

``export_set(design, out_dir)`` builds the parts (``handcad.parts.build_parts``),
writes everything into a temporary folder next to ``out_dir``, checks the
files it wrote (:mod:`handcad.check`, the same code as ``handcad check``),
runs the extra ``writers``, hashes every file into ``manifest.json`` and only
then replaces ``out_dir`` by renaming. A failure (an error, or a failed
check without ``force``) leaves the previous folder untouched.

Layout of the folder::

    opt.json                      design.dumps(design)
    parts/<material>/<part>.stl   binary STL, mm, print orientation, one solid, pla / tpu
    pet/<part>.dxf, pet/<part>.svg  laser outlines, mm, offset outward by kerf / 2
    hand.step                     the assembly at the open pose (header timestamp fixed)
    hand.glb                      every part (bought envelopes too) at the open pose, world mm
    (a left hand, design.side: every mesh, solid and print orientation mirrored x -> -x; the parts' meta,
    the contacts and the assembly record stay in the right hand's frame, as the checks read them:
    handcad.core.frames)
    manifest.json                 every file's SHA-256; parts (material, quantity, volume,
                                  canonical mesh hash of the world-open mesh, handcad.core.mesh.mesh_hash);
                                  every check with its figure; parameters (design hash)

Every byte is a function of the design and the parameters: no timestamps,
no random names, no timings in any file.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from handcad.check.integrity import HASH_KEY, manifest_hash
from handcad.check.limits import Limits
from handcad.check.model import load_model
from handcad.check.report import ChecksFailed, Report, jsonable, round_figure
from handcad.check.run import run_checks
from handcad.check.slicer import slice_files, slicer_path
from handcad.core import mesh as M
from handcad.core.catalogue import material, printer_profile
from handcad.core.errors import HandcadError, InputError
from handcad.core.frames import side_matrix, sided
from handcad.core.fileio import json_text, make_temp_dir, preflight, remove_stale, temp_path
from handcad.core.partset import MATERIALS, NO_RECORD, PRINTABLE
from handcad.core.tolerances import TOLERANCES
from handcad.design import schema as D
from handcad.export.assemblies import glb_bytes, write_step
from handcad.export.outline import dxf_text, kerf_offset, svg_text

MANIFEST_SCHEMA = 1
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass
class ExportContext:
    """What a writer ``(folder, context) -> None`` may read (it must not change it)."""
    design: object
    parts: list                 # the Part objects
    meshes: dict                # part name -> trimesh, the files' world coordinates at the open pose (sided)
    report: Report              # the checks (empty when checks=False)
    manifest: dict              # the manifest so far: parts, contacts, parameters (no files yet)
    folder: Path                # the temporary folder being written
    extra: dict = field(default_factory=dict)


def kerf_default() -> float:
    try:
        return float(material("pet").get("laser_kerf_mm", TOLERANCES.laser_kerf_mm))
    except HandcadError:
        return TOLERANCES.laser_kerf_mm


def slice_folder(folder: Path, table: list, printer: dict) -> dict:
    """Part name -> {"grams", "time_s", "material"} for every STL, one slicer run each; {} without the slicer."""
    if slicer_path() is None:
        return {}
    mats = {e["name"]: e["material"] for e in table}
    res = slice_files(folder, [(e["name"], e["file"], e["material"]) for e in table if e.get("file")], printer)
    return {n: {"grams": r["grams"], "time_s": r["seconds"], "material": mats[n]} for n, r in res.items() if r["ok"]}


def _sha256_bytes(b: bytes) -> str:
    return hashlib.sha256(b).hexdigest()


def _meta_json(meta: dict) -> dict:
    return jsonable(meta or {})


def _drop_to_bed(T, mesh_world):
    """print_transform followed by the shift that puts the lowest point on z = 0."""
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError("print_transform", T.tolist() if T.size < 32 else T.shape, "must be a finite 4x4 matrix")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise InputError("print_transform", np.round(T, 4).tolist(), "must be a rigid motion (rotation + translation)")
    v = np.asarray(mesh_world.vertices) @ R.T + T[:3, 3]
    S = np.eye(4)
    S[2, 3] = -float(v[:, 2].min())
    return S @ T


def _validate(parts) -> None:
    names = set()
    for p in parts:
        if not isinstance(p.name, str) or not _NAME.match(p.name):
            raise InputError("part.name", p.name, "letters, digits, _ . - (a file name)")
        if p.name in names:
            raise InputError("part.name", p.name, "two parts have this name")
        names.add(p.name)
        if p.material not in MATERIALS:
            raise InputError(f"{p.name}.material", p.material, f"one of {', '.join(MATERIALS)}")
        if isinstance(p.quantity, bool) or not isinstance(p.quantity, (int, np.integer)) or p.quantity < 1:
            raise InputError(f"{p.name}.quantity", p.quantity, "a whole number >= 1")
        if p.material == "pet" and not getattr(p, "outline", None):
            raise InputError(f"{p.name}.outline", None, "a PET part needs its outline polylines")


def _files(folder: Path) -> dict:
    out = {}
    for path in sorted(folder.rglob("*")):
        if path.is_file() and path.name != "manifest.json":
            rel = path.relative_to(folder).as_posix()
            data = path.read_bytes()
            out[rel] = {"sha256": _sha256_bytes(data), "bytes": len(data)}
    return out


def manifest_text(manifest: dict) -> str:
    return json_text(manifest)


def prepare_out(out_dir) -> Path:
    """Check ``out`` before any work (writable, a handcad folder or new) and remove handcad's stale
    temporaries beside it; the folder to publish into (a symlink's target)."""
    text = os.fspath(out_dir)
    preflight("out", text, folder=True)
    out_dir = Path(text)
    if out_dir.is_symlink():
        out_dir = out_dir.resolve()        # publish into the link's folder; the link stays
    if out_dir.is_dir() and not (out_dir / "manifest.json").exists():
        foreign = sorted(p.name for p in out_dir.iterdir() if p.name != "opt.json")
        if foreign:
            raise InputError("out", text, f"is not a handcad export folder (holds {foreign[0]!r}); "
                             "remove it or choose another folder")
    remove_stale(out_dir)
    return out_dir


def publish(tmp: Path, out_dir: Path) -> None:
    """Replace out_dir by tmp with renames: out_dir -> .old, tmp -> out_dir, remove .old."""
    old = None
    if out_dir.exists():
        old = temp_path(out_dir, "old")
        os.replace(out_dir, old)
    try:
        os.replace(tmp, out_dir)
    except BaseException:
        if old is not None:
            os.replace(old, out_dir)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def export_set(design, out_dir: Path, *, force: bool = False, parts=None, checks: bool = True, writers=(),
               assembly=None, poses=None, printer: str | None = None, kerf_mm: float | None = None,
               tolerance: float = TOLERANCES.mesh_mm, angular_tolerance: float = TOLERANCES.mesh_angular_rad,
               motion: bool = True, step: bool = True, slice: bool = False, progress=None, params=None) -> dict:
    """Build, write, check and publish the part set of ``design`` into ``out_dir``; the manifest.

    force: publish even when checks fail (the failures stay in the manifest).
    parts: the Part list (default ``handcad.parts.build_parts(design, params)``; params a
    :class:`handcad.parts.params.PartParams`, None for the defaults).
    assembly: the module with contacts and to_cq_assembly (default ``handcad.parts.assembly``);
    poses: the one with Pose and body_transforms the checks move the bodies by (default
    ``handcad.design.poses``). slice: run prusa-slicer on every STL
    (when on PATH) and record grams and print time (``context.extra["slicer"]``,
    manifest ``slicer``). progress: called with each stage's name as it starts
    (:class:`handcad.core.progress.Stages`). Raises :class:`handcad.check.report.ChecksFailed`
    (exit 1) when a check fails and ``force`` is false; the previous folder stays.
    """
    stage = progress or (lambda name: None)
    out_dir = prepare_out(out_dir)
    stage("build parts")
    if parts is None:
        from handcad.parts import build_parts
        parts = build_parts(design, params)
    if assembly is None:
        from handcad.parts import assembly
    if poses is None:
        from handcad.design import poses
    parts = sorted(parts, key=lambda p: p.name)
    _validate(parts)
    kerf = kerf_default() if kerf_mm is None else float(kerf_mm)
    prof = printer_profile(printer)
    limits = Limits.for_printer(prof)

    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = make_temp_dir(out_dir)
    try:
        stage("write parts")
        opt_text = D.dumps(design)
        (tmp / "opt.json").write_text(opt_text, encoding="utf-8")
        meshes, table = _write_parts(tmp, parts, kerf, tolerance, angular_tolerance, design.side)
        (tmp / "hand.glb").write_bytes(glb_bytes(meshes, {p.name: p.material for p in parts}))
        if step:
            write_step(tmp / "hand.step", parts, design, assembly)
        manifest = {
            "schema": MANIFEST_SCHEMA,
            "design": design.name,
            "side": design.side,
            "parameters": _parameters(opt_text, tolerance, angular_tolerance, kerf, prof, limits),
            "printer": prof,
            "parts": table,
            "contacts": _contacts(assembly, parts),
        }
        record = assembly.assembly_record(parts, design) if hasattr(assembly, "assembly_record") else NO_RECORD
        if record is not NO_RECORD:                      # the parts stage's assembly record (handcad.check.record)
            manifest["assembly"] = jsonable(record)
        stage("check")
        report = _check(tmp, manifest, meshes, limits, poses, checks, motion)
        if not report.ok and not force:       # refused: no slicing, no writers (the repair step may try another)
            raise ChecksFailed(report, where=f"{out_dir}: not written, ")
        ctx = ExportContext(design=design, parts=parts, meshes=meshes, report=report, manifest=manifest, folder=tmp)
        if slice:
            stage("slice")
            ctx.extra["slicer"] = manifest["slicer"] = slice_folder(tmp, table, prof)
        for w in writers:
            stage(getattr(w, "__name__", "writer").removesuffix("_writer"))
            w(tmp, ctx)
        manifest["checks"] = report.to_dict()
        manifest["files"] = _files(tmp)
        manifest[HASH_KEY] = manifest_hash(json.loads(manifest_text(manifest)))   # last: over everything else
        (tmp / "manifest.json").write_text(manifest_text(manifest), encoding="utf-8", newline="")
        if not report.ok and not force:
            raise ChecksFailed(report, where=f"{out_dir}: not written, ")
        stage("publish")
        publish(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return manifest


def _write_parts(tmp: Path, parts, kerf: float, tolerance: float, angular_tolerance: float,
                 side: str = "right") -> tuple[dict, list]:
    """Mesh every part; write the printed ones' STLs and the PET ones' outlines. (meshes by name, in the
    files' world: mirrored x -> -x for a left hand; the manifest's part table).

    A left hand's part is the right one's mesh mirrored, printed in the mirrored orientation (S T S, still
    a rigid motion; its z, so its bed face, unchanged). A PET sheet is flat: its mirror is the same sheet
    turned over, so its outline files are the right hand's."""
    from handcad.parts.tessellate import tessellate

    S = side_matrix(side)
    meshes, table = {}, []
    for p in parts:
        mw = tessellate(p.shape, tolerance, angular_tolerance)
        if side != "right":
            mw = M.transformed(mw, S)
        meshes[p.name] = mw
        T_print = sided(p.print_transform, side)
        entry = {"name": p.name, "family": p.family, "material": p.material, "quantity": int(p.quantity),
                 "body": p.body, "meta": _meta_json(p.meta), "file": None,
                 "mesh_sha256": M.mesh_hash(mw),
                 "print_transform": np.round(T_print, 9).tolist()}
        if p.material in PRINTABLE:
            T = _drop_to_bed(T_print, mw)
            rel = f"parts/{p.material}/{p.name}.stl"
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            M.write_stl(tmp / rel, M.transformed(mw, T))
            entry["file"] = rel
            entry["print_transform"] = np.round(T, 9).tolist()
        elif p.material == "pet":
            rings = kerf_offset(p.outline, kerf)
            (tmp / "pet").mkdir(exist_ok=True)
            (tmp / f"pet/{p.name}.dxf").write_text(dxf_text(rings), encoding="ascii", newline="")
            (tmp / f"pet/{p.name}.svg").write_text(svg_text(rings), encoding="utf-8", newline="")
            entry["outline_files"] = [f"pet/{p.name}.dxf", f"pet/{p.name}.svg"]
            entry["kerf_mm"] = kerf
        table.append(entry)
    return meshes, table


def _parameters(opt_text: str, tolerance, angular_tolerance, kerf, prof, limits) -> dict:
    """The manifest's ``parameters``: the design's hash and every tolerance and limit the set was made with."""
    return {
        "design_sha256": _sha256_bytes(opt_text.encode("utf-8")),
        "tolerance_mm": tolerance, "angular_tolerance_rad": angular_tolerance,
        "laser_kerf_mm": kerf, "printer": prof["name"],
        "limits": {"min_wall_mm": limits.min_wall_mm, "flexure_min_wall_mm": limits.flexure_min_wall_mm,
                   "collision_tolerance_mm3": limits.tolerances.collision_mm3,
                   "sweep_steps": limits.sweep_steps, "thumb_grid": limits.thumb_grid,
                   "pinch_gap_max_mm": limits.pinch_gap_max_mm, "gap_search_mm": limits.gap_search_mm},
    }


def _contacts(assembly, parts) -> list[dict]:
    """The assembly's intended contacts as manifest rows, sorted by part names."""
    contacts = []
    if hasattr(assembly, "contacts"):
        for key, (lo, hi) in assembly.contacts(parts).items():
            a, b = sorted(getattr(k, "name", k) for k in key)
            contacts.append({"a": a, "b": b, "min_mm": float(lo), "max_mm": float(hi)})
    contacts.sort(key=lambda c: (c["a"], c["b"]))
    return contacts


def _check(tmp: Path, manifest: dict, meshes: dict, limits, poses, checks: bool, motion: bool) -> Report:
    """Run the checks on the files just written (as ``handcad check`` reads them) and put each part's
    volume and solid mass in the manifest's part table."""
    table = manifest["parts"]
    report = Report()
    if checks:
        model = load_model(tmp, manifest)
        report = run_checks(model, limits, poses, motion=motion)
        vols = {n: g.manifold.volume() for n, g in model.parts.items()}
        for e in table:
            e["volume_mm3"] = round_figure(vols.get(e["name"]))
    else:
        for e in table:
            e["volume_mm3"] = round_figure(meshes[e["name"]].volume)
    for e in table:
        mat = material(e["material"]) if e["material"] != "bought" else {}
        if "density_g_cm3" in mat and e["volume_mm3"] is not None:
            e["solid_mass_g"] = round_figure(e["volume_mm3"] / 1000.0 * float(mat["density_g_cm3"]))
    return report
