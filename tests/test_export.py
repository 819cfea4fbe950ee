"""handcad.export.folder.export_set and handcad.core.mesh: layout, reproducible bytes, atomic replacement."""
from __future__ import annotations

import hashlib
import json
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import fixtures_check as FX  # noqa: E402

from handcad.check.model import read_glb  # noqa: E402
from handcad.check.part import components  # noqa: E402
from handcad.check.report import ChecksFailed  # noqa: E402
from handcad.check.run import check_folder  # noqa: E402
from handcad.core import mesh as M  # noqa: E402
from handcad.export.assemblies import STEP_TIMESTAMP  # noqa: E402
from handcad.export.outline import kerf_offset  # noqa: E402
from handcad.parts.tessellate import tessellate  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp") / "set"
    return out, FX.export_fake(out)


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def tree(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): sha(p) for p in sorted(folder.rglob("*")) if p.is_file()}


# --- mesh ---------------------------------------------------------------------------

def test_tessellation_ignores_the_shapes_cached_mesh():
    import cadquery as cq
    s = cq.Solid.makeCylinder(10, 20)
    fresh = tessellate(s, 0.01)
    s.tessellate(2.0, 1.0)                 # a coarse relative mesh cached on the shape
    again = tessellate(s, 0.01)
    assert M.mesh_hash(fresh) == M.mesh_hash(again)
    coarse = tessellate(s, 0.5, 0.5)
    assert len(coarse.faces) < len(fresh.faces)
    assert fresh.volume == pytest.approx(np.pi * 100 * 20, rel=2e-3) and fresh.is_watertight


def test_stl_is_deterministic_binary_and_roundtrips(tmp_path):
    import trimesh
    m = trimesh.creation.icosphere(2, 5.0)
    b = M.stl_bytes(m)
    assert b[:80] == bytes(80) and struct.unpack_from("<I", b, 80)[0] == len(m.faces)
    assert len(b) == 84 + 50 * len(m.faces) and M.stl_bytes(m) == b
    M.write_stl(tmp_path / "s.stl", m)
    r = M.read_stl(tmp_path / "s.stl")
    assert r.is_watertight and len(r.vertices) == len(m.vertices)
    assert M.to_manifold(r).status().name == "NoError"


def test_mesh_hash_ignores_order_but_not_geometry():
    import trimesh
    m = trimesh.creation.box((1, 2, 3))
    p = m.copy()
    rng = np.random.default_rng(0)
    p.faces = p.faces[rng.permutation(len(p.faces))][:, [1, 2, 0]]
    assert M.mesh_hash(m) == M.mesh_hash(p)
    q = m.copy()
    q.vertices[0] += 0.01
    assert M.mesh_hash(m) != M.mesh_hash(q)
    flipped = m.copy()
    flipped.faces = flipped.faces[:, ::-1]
    assert M.mesh_hash(m) != M.mesh_hash(flipped)


# --- layout -------------------------------------------------------------------------

def test_layout_and_manifest(exported):
    out, man = exported
    files = set(man["files"])
    assert {"opt.json", "hand.step", "hand.glb", "parts/pla/palm.stl", "parts/tpu/index_flexure.stl",
            "pet/palm_strip.dxf", "pet/palm_strip.svg"} <= files
    assert "manifest.json" not in files and not any("servo_index" in f for f in files)   # bought: no file
    assert tree(out).keys() - {"manifest.json"} == files
    for rel, info in man["files"].items():
        assert sha(out / rel) == info["sha256"] and (out / rel).stat().st_size == info["bytes"]
    assert json.loads((out / "manifest.json").read_text()) == man
    from handcad.design import schema as D
    assert (out / "opt.json").read_text() == D.dumps(D.paper_design())
    assert man["parameters"]["design_sha256"] == sha(out / "opt.json")
    parts = {p["name"]: p for p in man["parts"]}
    assert parts["palm_strip"]["quantity"] == 2 and parts["palm_strip"]["material"] == "pet"
    assert parts["palm"]["volume_mm3"] > 1000 and parts["palm"]["solid_mass_g"] > 1
    assert man["checks"]["ok"] and all({"name", "figure", "limit", "unit", "ok"} <= set(c) for c in man["checks"]["checks"])


def test_stls_lie_on_the_bed_in_print_orientation(exported):
    out, man = exported
    for p in man["parts"]:
        if not p["file"]:
            continue
        m = M.read_stl(out / p["file"])
        assert m.bounds[0][2] == pytest.approx(0.0, abs=1e-4), p["name"]
        assert m.is_watertight and len(components(m) and [1]) == 1
    strip = next(p for p in man["parts"] if p["name"] == "palm_strip")
    assert strip["file"] is None
    # the print transform maps the STL back onto the world geometry of the GLB
    glb = read_glb(out / "hand.glb")
    palm = next(p for p in man["parts"] if p["name"] == "palm")
    back = M.transformed(M.read_stl(out / palm["file"]), np.linalg.inv(palm["print_transform"]))
    assert np.allclose(back.bounds, glb["palm"].bounds, atol=1e-3)


def test_pet_outline_offset_by_half_kerf(exported):
    import ezdxf
    out, man = exported
    kerf = man["parameters"]["laser_kerf_mm"]
    doc = ezdxf.readfile(out / "pet/palm_strip.dxf")
    pts = np.array([(v.dxf.location.x, v.dxf.location.y) for e in doc.modelspace().query("POLYLINE") for v in e.vertices])
    w, h = pts.max(axis=0) - pts.min(axis=0)
    assert (w, h) == (pytest.approx(10 + kerf, abs=1e-3), pytest.approx(25 + kerf, abs=1e-3))
    svg = (out / "pet/palm_strip.svg").read_text()
    assert svg.startswith("<?xml") and 'width="' in svg and "mm" in svg and "<path" in svg


def test_kerf_offset_grows_outside_and_shrinks_holes():
    outer = np.array([[0, 0], [20, 0], [20, 10], [0, 10]], float)
    hole = np.array([[5, 3], [9, 3], [9, 7], [5, 7]], float)
    rings = kerf_offset([outer, hole], 0.2)
    from shapely.geometry import Polygon
    assert len(rings) == 2
    o, h = Polygon(rings[0]), Polygon(rings[1])
    assert o.bounds == pytest.approx((-0.1, -0.1, 20.1, 10.1), abs=1e-6)
    assert h.bounds == pytest.approx((5.1, 3.1, 8.9, 6.9), abs=1e-6)
    with pytest.raises(Exception):
        kerf_offset([outer], -1)


def test_step_header_has_a_fixed_timestamp(exported):
    out, _ = exported
    head = (out / "hand.step").read_text()[:2000]
    assert STEP_TIMESTAMP in head and "PRODUCT('palm'" in (out / "hand.step").read_text()


def test_same_inputs_same_bytes_across_processes(tmp_path):
    outs = [tmp_path / "a", tmp_path / "b"]
    for o in outs:                      # one after the other: two cores, no parallel heavy jobs
        r = subprocess.run([sys.executable, str(HERE / "fixtures_check.py"), str(o)], capture_output=True, text=True,
                           cwd=str(HERE.parent), timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
    ta, tb = tree(outs[0]), tree(outs[1])
    assert ta == tb, sorted(k for k in ta if ta.get(k) != tb.get(k))
    assert any(k.endswith(".stl") for k in ta) and "manifest.json" in ta


# --- atomic replacement -----------------------------------------------------------------

def test_failing_export_leaves_the_previous_folder_untouched(exported, tmp_path):
    import shutil
    out = tmp_path / "set"
    shutil.copytree(exported[0], out)
    before = tree(out)
    from handcad.design import schema as D
    huge = FX.Part("huge_plate", "palm", "pla", 1, FX._box(np.eye(4), (-150, 150), (100, 110), (0, 10)), "palm")
    parts = FX.build_parts(D.paper_design(), extra=[huge])
    with pytest.raises(ChecksFailed) as err:
        FX.export_fake(out, parts=parts, motion=False, step=False)
    assert "bed_fit" in str(err.value) and "huge_plate" in str(err.value)
    assert err.value.report.failures()[0].name == "bed_fit"
    assert tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["set"]          # no temporary folder left


def test_writer_error_leaves_the_previous_folder_untouched(exported, tmp_path):
    import shutil
    out = tmp_path / "set"
    shutil.copytree(exported[0], out)
    before = tree(out)

    def broken(folder, ctx):
        (folder / "half.txt").write_text("partial")
        raise RuntimeError("writer broke")
    with pytest.raises(RuntimeError):
        FX.export_fake(out, writers=[broken], motion=False, step=False)
    assert tree(out) == before and sorted(p.name for p in tmp_path.iterdir()) == ["set"]


def test_force_publishes_with_the_failures_recorded(tmp_path):
    from handcad.design import schema as D
    huge = FX.Part("huge_plate", "palm", "pla", 1, FX._box(np.eye(4), (-150, 150), (100, 110), (0, 10)), "palm")
    man = FX.export_fake(tmp_path / "set", parts=FX.build_parts(D.paper_design(), extra=[huge]), force=True,
                         motion=False, step=False)
    assert not man["checks"]["ok"]
    fails = [c for c in man["checks"]["checks"] if not c["ok"]]
    assert [(c["name"], c["parts"]) for c in fails] == [("bed_fit", ["huge_plate"])]
    assert (tmp_path / "set/parts/pla/huge_plate.stl").exists()


def test_writers_add_files_that_the_manifest_hashes(tmp_path):
    seen = {}

    def bom(folder, ctx):
        seen["names"] = sorted(ctx.meshes)
        seen["checks"] = ctx.report.ok
        (folder / "bom.csv").write_text("item,qty\n")
    man = FX.export_fake(tmp_path / "set", writers=[bom], motion=False, step=False)
    assert man["files"]["bom.csv"]["sha256"] == sha(tmp_path / "set/bom.csv")
    assert "palm" in seen["names"] and seen["checks"] is True


def test_refuses_to_replace_a_foreign_folder(tmp_path):
    from handcad.core.errors import InputError
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine/thesis.tex").write_text("precious")
    with pytest.raises(InputError, match="not a handcad export folder"):
        FX.export_fake(tmp_path / "mine", motion=False, step=False)
    assert (tmp_path / "mine/thesis.tex").read_text() == "precious"


def test_bad_parts_are_input_errors(tmp_path):
    from handcad.core.errors import InputError
    from handcad.design import schema as D
    parts = FX.build_parts(D.paper_design())
    parts[0].material = "wood"
    with pytest.raises(InputError, match="material"):
        FX.export_fake(tmp_path / "s", parts=parts)
    parts = FX.build_parts(D.paper_design())
    parts[1].name = parts[0].name
    with pytest.raises(InputError, match="two parts"):
        FX.export_fake(tmp_path / "s", parts=parts)
    assert not (tmp_path / "s").exists()


def test_real_paper_design_exports_and_rechecks(paper_set):
    """The parts layer's real hand (the session's export of the paper design): every file hashed, every check
    family reported, re-check agrees."""
    out = paper_set
    man = json.loads((out / "manifest.json").read_text())
    assert (out / "hand.step").exists() and (out / "hand.glb").exists()
    assert all(sha(out / rel) == info["sha256"] for rel, info in man["files"].items())
    names = {c["name"] for c in man["checks"]["checks"]}
    assert names >= {"manifold", "one_body", "volume", "bed_fit", "wall_thickness", "cable_channel",
                     "contact_clearance", "static_overlap", "motion_collision", "finger_gap", "pinch", "grasp_size"}
    stls = [p for p in man["parts"] if p["file"]]
    assert stls and all(p["material"] in ("pla", "tpu") for p in stls)
    assert not any(p["file"] for p in man["parts"] if p["material"] in ("pet", "bought"))
    again = check_folder(out)
    assert [c.to_dict() for c in again.results if c.name not in ("file_hash", "manifest_hash")] == man["checks"]["checks"]
