"""What the checks read: a part set's folder (manifest, opt.json, STLs, hand.glb) as a :class:`Model` of
:class:`PartGeom` meshes in world coordinates at the open pose, in the right hand's frame (a left hand's
files are mirrored back, :mod:`handcad.core.frames`; ``mesh_print`` stays the file)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from handcad.core.catalogue import printer_profile
from handcad.core.errors import InputError
from handcad.core.frames import side_matrix, sided
from handcad.check.record import ABSENT
from handcad.core.mesh import read_stl, to_manifold, transformed
from handcad.design import schema as D


@dataclass
class PartGeom:
    name: str
    family: str
    material: str
    quantity: int
    body: str
    print_transform: np.ndarray
    meta: dict
    mesh_world: object = None     # trimesh at the open pose, world coords
    mesh_print: object = None     # trimesh in print orientation (printable parts)
    _man: object = None

    @property
    def manifold(self):
        if self._man is None:
            self._man = to_manifold(self.mesh_world)
        return self._man


@dataclass
class Model:
    design: object
    parts: dict                   # name -> PartGeom, in name order
    contacts: dict                # (a, b) sorted names -> (min_mm, max_mm)
    printer: dict
    assembly: object = ABSENT     # manifest["assembly"]: a dict, None (explicitly none), or ABSENT
    unreadable: dict = field(default_factory=dict)   # file (relative) -> why it could not be read


def read_part_stl(path: Path):
    """A part's STL as a mesh; ValueError says why it is unusable (truncated, empty, random, not finite)."""
    mesh = read_stl(path)
    if len(mesh.faces) == 0:
        raise ValueError("no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise ValueError("non-finite vertex coordinates")
    return mesh


def load_model(folder: Path, manifest: dict) -> Model:
    """Read a written part set back: STLs (print orientation -> world), PET / bought from hand.glb."""

    folder = Path(folder)
    design = D.loads((folder / "opt.json").read_text(encoding="utf-8"), source=str(folder / "opt.json"))
    glb = None
    parts, unreadable = {}, {}
    for p in manifest["parts"]:
        T = np.asarray(p["print_transform"], dtype=float)
        g = PartGeom(name=p["name"], family=p["family"], material=p["material"], quantity=int(p["quantity"]),
                     body=p["body"], print_transform=T, meta=p.get("meta") or {})
        if p.get("file"):
            path = folder / p["file"]
            if not path.is_file():
                continue                   # reported by the file checks
            try:
                g.mesh_print = read_part_stl(path)
            except (ValueError, OSError) as err:
                unreadable[p["file"]] = f"not a usable binary STL: {str(err).replace(str(path) + ': ', '')}"
                continue
            g.mesh_world = transformed(g.mesh_print, np.linalg.inv(T))
        else:
            if glb is None:
                try:
                    glb = read_glb(folder / "hand.glb")
                except Exception as err:  # noqa: BLE001 - any parse failure of a damaged GLB is reported
                    unreadable["hand.glb"] = f"not a readable GLB: {type(err).__name__}"
                    glb = {}
            if p["name"] not in glb:
                continue
            g.mesh_world = glb[p["name"]]
        if design.side != "right":         # a left hand's files, read back into the right hand's frame
            g.mesh_world = transformed(g.mesh_world, side_matrix(design.side))
            g.print_transform = sided(T, design.side)
        parts[g.name] = g
    contacts = {tuple(sorted((c["a"], c["b"]))): (float(c["min_mm"]), float(c["max_mm"]))
                for c in manifest.get("contacts", [])}
    printer = manifest.get("printer") or printer_profile(None)
    return Model(design=design, parts=dict(sorted(parts.items())), contacts=contacts, printer=printer,
                 assembly=manifest.get("assembly", ABSENT), unreadable=unreadable)


def read_glb(path: Path) -> dict:
    import trimesh
    if not path.is_file():
        return {}
    scene = trimesh.load(str(path), file_type="glb", force="scene")
    out = {}
    for node in scene.graph.nodes_geometry:
        T, gname = scene.graph[node]
        m = scene.geometry[gname].copy()
        m.apply_transform(T)
        m.merge_vertices()
        out[node] = m
    return out


def read_manifest(folder: Path) -> dict:
    folder = Path(folder)
    if not folder.exists():
        raise InputError("DIR", str(folder), "no such folder")
    if not folder.is_dir():
        raise InputError("DIR", str(folder), "not a folder")
    path = folder / "manifest.json"
    if not path.is_file():
        raise InputError("DIR", str(folder), "no manifest.json: not a handcad export folder")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise InputError("manifest.json", str(path), f"not valid JSON ({err})") from None
    if not isinstance(manifest, dict) or not isinstance(manifest.get("parts"), list) \
            or not isinstance(manifest.get("files"), dict):
        raise InputError("manifest.json", str(path), "missing 'parts' or 'files'")
    if not (folder / "opt.json").is_file():
        raise InputError("DIR", str(folder), "no opt.json")
    return manifest
