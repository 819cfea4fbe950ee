"""Issue 5: the BOM, the calibration, the checklist and the pictures of an exported set."""
import csv
import json
import math
import re
import shutil
import subprocess

import numpy as np
import pytest

from handcad.control.calibration_io import load_calibration
from handcad.core import mesh as M
from handcad.design import kinematics as K
from handcad.design import schema as D
from handcad.export import bom as B
from handcad.export import calibration as CAL

PRESETS = ("open", "rest", "medium_wrap", "large_diameter", "small_diameter", "pinch", "lateral", "writing_tripod")


def manifest(folder):
    return json.loads((folder / "manifest.json").read_text())


# --- BOM -----------------------------------------------------------------------

def read_bom(folder):
    with open(folder / "bom.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_bom_has_a_row_per_part_and_item(paper_set):
    rows = read_bom(paper_set)
    printed = {p["name"] for p in manifest(paper_set)["parts"] if p["material"] in ("pla", "tpu")}
    assert {r["item"] for r in rows if r["kind"] == "printed"} == printed
    servos = [r for r in rows if r["item"].startswith("servo ") and "screw" not in r["item"]]
    assert sum(float(r["quantity"]) for r in servos) == 5
    assert any("Maestro" in r["item"] for r in rows)
    assert len([r for r in rows if "tendon" in r["item"]]) == 5          # index, middle, ring, pinky, thumb
    assert any(r["kind"] == "cut" and r["material"] == "pet" for r in rows)
    # fasteners counted from the CAD: the paper design's 40 M2 (30 in the digits and pulleys, two per servo mount
    # through the palm's back wall) and 8 M2.5 (the lid's four, their length from the rim's stack, and the base
    # plate's four into the wrist socket, the catalogue's M2.5 x 10)
    screws = {}
    for r in rows:
        if "screw" in r["item"] and "M" in r["item"][:2]:
            screws[r["item"].split()[0]] = screws.get(r["item"].split()[0], 0.0) + float(r["quantity"])
    assert screws == {"M2": 40, "M2.5": 8}
    assert any(r["item"].startswith("M2.5 x") and "ISO 4762" in r["item"] and float(r["quantity"]) == 4 for r in rows)
    for r in rows:
        assert r["source"] and float(r["quantity"]) > 0
        assert float(r["unit_cost_usd"]) >= 0 and float(r["unit_mass_g"]) >= 0
        if r["kind"] != "printed":
            assert r["date"]


def test_bom_totals_recomputed_from_rows(paper_set):
    rows = read_bom(paper_set)
    mass = sum(float(r["quantity"]) * float(r["slicer_mass_g"] or r["unit_mass_g"]) for r in rows if r["in_hand"] == "yes")
    cost = sum(float(r["quantity"]) * float(r["unit_cost_usd"]) for r in rows)
    md = (paper_set / "bom.md").read_text()
    m_md = float(re.search(r"\*\*Hand mass\*\*[^:]*: (\d+) g", md).group(1))
    c_md = float(re.search(r"\*\*Total cost\*\*: \$([\d.]+)", md).group(1))
    assert m_md == pytest.approx(mass, abs=1.0)          # rows are rounded in the CSV
    assert c_md == pytest.approx(cost, abs=0.05)
    assert "333" in md and "175" in md                    # the paper's figures beside ours
    assert 150 < mass < 600 and 20 < cost < 400


def test_printed_mass_model():
    mat = {"perimeters": 3, "line_width_mm": 0.4, "infill": 0.4, "density_g_cm3": 1.24}
    # a 10 mm cube: shell 600 mm^2 x 1.2 mm = 720 mm^3 solid, the other 280 at 40 %
    assert B.printed_mass_g(1000.0, 600.0, mat) == pytest.approx((720 + 0.4 * 280) * 1.24e-3)
    # a thin part is solid
    assert B.printed_mass_g(100.0, 400.0, mat) == pytest.approx(100 * 1.24e-3)


# --- calibration -------------------------------------------------------------------

def _world_mesh(folder, name):
    entry = next(p for p in manifest(folder)["parts"] if p["name"] == name)
    mesh = M.read_stl(folder / entry["file"])
    mesh.apply_transform(np.linalg.inv(np.asarray(entry["print_transform"], dtype=float)))
    return mesh


def test_excursion_matches_a_hand_calculation(paper_set):
    """Measure the cable channel's offset from the strip plane on the index link's mesh at two sections, extend
    the line to the joints (it slopes: 2.6 mm out at the base joint, 2.0 mm at the distal one), then
    excursion = base arm x base travel + distal arm x distal travel, in radians."""
    d = D.paper_design()
    mesh = _world_mesh(paper_set, "index_link1_palmar")
    local = mesh.copy()
    local.apply_transform(np.linalg.inv(K.finger_base2world(d, "index")))
    import trimesh
    l1, gap = d.fingers["index"].l1, 3.0

    def centre_y(z):
        segs = trimesh.intersections.mesh_plane(local, plane_normal=(0, 0, 1), plane_origin=(0, 0, z))
        pts = segs.reshape(-1, 3)
        # the section's only curve strictly inside the half-shell, palmar of the strip pocket: the channel
        inner = pts[(np.abs(pts[:, 0]) < 2.0) & (pts[:, 1] < -0.7) & (pts[:, 1] > -3.9)]
        assert len(inner) >= 8
        return 0.5 * (inner[:, 1].min() + inner[:, 1].max())
    z1, z2 = 0.3 * l1, 0.7 * l1
    y1, y2 = centre_y(z1), centre_y(z2)
    at = lambda z: y1 + (y2 - y1) * (z - z1) / (z2 - z1)
    arm_base, arm_distal = -at(gap / 2), -at(l1 - gap / 2)      # palmar of the strip plane y = 0
    assert (arm_base, arm_distal) == (pytest.approx(2.6, abs=0.05), pytest.approx(2.0, abs=0.05))
    cal = json.loads((paper_set / "calibration.json").read_text())
    s = cal["servos"]["index"]
    assert s["excursion_mm"] == pytest.approx(arm_base * math.radians(110) + arm_distal * math.radians(120), abs=0.05)
    assert s["tendon"]["index"]["moment_arms_mm"] == {"base": pytest.approx(2.6), "distal": pytest.approx(2.0)}
    turn = math.radians(s["closed"]["angle_deg"] - s["open"]["angle_deg"]) * s["direction"]
    assert turn * s["pulley_radius_mm"] == pytest.approx(s["excursion_mm"], rel=1e-6)


def test_calibration_loads_and_stays_in_travel(paper_set):
    cal = load_calibration(paper_set / "calibration.json")
    assert cal.design_sha256 if hasattr(cal, "design_sha256") else True
    doc = json.loads((paper_set / "calibration.json").read_text())
    assert doc["design"]["sha256"] == CAL.design_sha256(D.paper_design())
    for name, s in doc["servos"].items():
        for end in ("open", "closed"):
            assert 0.0 <= s[end]["angle_deg"] <= s["travel_deg"]
            assert s["pulse_min_us"] <= s[end]["pulse_us"] <= s["pulse_max_us"]
        assert s["speed_limit"] > 0 and s["accel_limit"] > 0
    assert doc["timing"]["thumb_lead_s"] == 0.5


def test_every_preset_present_and_inside_the_calibrated_range(paper_set):
    cal = load_calibration(paper_set / "calibration.json")
    assert set(PRESETS) <= set(cal.presets)
    for pname in PRESETS:
        for sname, frac in cal.presets[pname].items():
            s = cal.servos[sname]
            assert 0.0 <= frac <= 1.0
            assert s.lo_us <= s.pulse(frac) <= s.hi_us


def test_changing_a_link_length_changes_the_calibration(paper_parts):
    from handcad.core.catalogue import load_hardware
    from handcad.parts import build_parts
    d, parts, _ = paper_parts                         # the session's build of the paper design
    longer = d.with_(fingers={**d.fingers, "index": D.FingerLinks(d.fingers["index"].l1 + 6.0, d.fingers["index"].l2)})
    hw = load_hardware()
    a, b = CAL.build(d, list(parts.values()), hw), CAL.build(longer, build_parts(longer), hw)
    assert a != b
    ta, tb = (x["servos"]["index"]["tendon"]["index"]["routed_length_mm"] for x in (a, b))
    assert tb == pytest.approx(ta + 6.0, abs=0.5)        # the tendon runs along the longer link
    assert a["design"]["sha256"] != b["design"]["sha256"]
    # a constant-moment-arm flexure pulls the same cable whatever the link length
    assert a["servos"]["index"]["excursion_mm"] == pytest.approx(b["servos"]["index"]["excursion_mm"])


def test_calibration_refuses_a_servo_that_cannot_turn_far_enough():
    from handcad.core.catalogue import load_hardware
    from handcad.core.errors import HandcadError
    from handcad.parts import build_parts
    d = D.paper_design()
    parts = build_parts(d)
    for p in parts:
        if p.family == "pulley":
            p.meta = {**p.meta, "radius_mm": 1.0}           # 8 mm of cable on a 1 mm pulley: 460 deg
    with pytest.raises(HandcadError, match="outside its catalogue travel"):
        CAL.build(d, parts, load_hardware())


# --- checklist in headless Chromium ------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (Debian package chromium)")


def chromium(tmp_path, *args):
    profile = tmp_path / "chromium-profile"
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


@needs_chromium
def test_checklist_renders_every_part_with_its_thumbnail(paper_set, tmp_path):
    url = (paper_set / "checklist.html").as_uri()
    r = chromium(tmp_path, "--dump-dom", url)
    assert r.returncode == 0, r.stderr[-500:]
    dom = r.stdout
    for p in manifest(paper_set)["parts"]:
        if p["material"] == "bought":
            continue
        row = re.search(rf"<tr data-part=\"{re.escape(p['name'])}\">(.*?)</tr>", dom, re.S)
        assert row, p["name"]
        assert 'src="data:image/png;base64,' in row.group(1)
        if p["name"].startswith("pulley_"):               # what the builder does beyond printing it
            assert "cable anchor" in row.group(1) and "stopper knot" in row.group(1)
        if p["name"] == "palm_lower":
            assert "wire exit" in row.group(1) and "wrist socket" in row.group(1)
    png = tmp_path / "checklist.png"
    r = chromium(tmp_path, f"--screenshot={png}", "--window-size=794,1123", url)
    assert r.returncode == 0 and png.stat().st_size > 10_000


@needs_chromium
@pytest.mark.skipif(shutil.which("pdftotext") is None, reason="pdftotext not installed (Debian package poppler-utils)")
def test_checklist_prints_on_a4_without_cut_rows(paper_set, tmp_path):
    pdf = tmp_path / "checklist.pdf"
    r = chromium(tmp_path, "--no-pdf-header-footer", f"--print-to-pdf={pdf}", (paper_set / "checklist.html").as_uri())
    assert r.returncode == 0 and pdf.exists()
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True).stdout
    assert re.search(r"Page size:\s+59[45]\.\d+ x 841\.\d+ pts \(A4\)", info)
    text = subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True).stdout
    pages = ["".join(pg.split()) for pg in text.split("\f")]       # cells may wrap inside a row
    # each part's row (its file path is printed nowhere else) sits whole on one page
    for p in manifest(paper_set)["parts"]:
        if p["material"] in ("pla", "tpu"):
            assert sum(p["file"] in pg for pg in pages) == 1, p["name"]
    assert len(pages) >= 3


# --- pictures ----------------------------------------------------------------------

@pytest.mark.parametrize("which", ["paper_set", "child_set"])
def test_pictures_exist_and_show_something(which, request):
    folder = request.getfixturevalue(which)
    import matplotlib.image as mpimg
    for name in ("hand.png", "workspaces.png"):
        img = mpimg.imread(folder / name)
        assert img.shape[0] >= 600 and img.shape[1] >= 1200
        ink = (img[..., :3] < 0.95).any(axis=-1).mean()
        assert 0.05 < ink < 0.9, (name, ink)              # neither blank nor a solid fill
    listed = {f for f in manifest(folder)["files"]}
    assert {"hand.png", "workspaces.png", "bom.csv", "bom.md", "calibration.json", "checklist.html"} <= listed


# --- real slicer on a real set -----------------------------------------------------

@pytest.mark.skipif(shutil.which("prusa-slicer") is None, reason="prusa-slicer not installed (Debian package prusa-slicer)")
def test_every_stl_of_a_real_set_slices(paper_set):
    from handcad.check.run import check_folder
    rep = check_folder(paper_set, slice=True, motion=False)
    sliced = {r.parts[0]: r for r in rep.results if r.name == "slice"}
    stls = {p["name"] for p in manifest(paper_set)["parts"] if p.get("file")}
    assert set(sliced) == stls
    for name, r in sliced.items():
        assert r.ok and r.figure > 0, (name, r.note)
        assert re.match(r"\d+\.\d+ h each", r.note)
    totals = rep.info["slicer"]
    assert totals["pla"]["grams"] > 50 and totals["tpu"]["grams"] > 0.5


def test_published_folder_is_readable(paper_set):
    assert paper_set.stat().st_mode & 0o777 == 0o755


def test_whole_set_byte_identical_in_another_process(paper_set, tmp_path):
    """Every file of the set (STL, STEP, GLB, DXF, SVG, BOM, calibration, checklist, PNGs) again
    from a separate process: the same bytes."""
    import sys
    out = tmp_path / "again"
    r = subprocess.run([sys.executable, "-m", "handcad", "export", "--params", "paper", "--out", str(out), "--force"],
                       capture_output=True, text=True, timeout=300)
    assert (out / "manifest.json").exists(), r.stderr[-800:]
    files, ours = manifest(out)["files"], manifest(paper_set)["files"]
    assert [f for f in files if files[f] != ours.get(f)] == []
    assert (out / "manifest.json").read_bytes() == (paper_set / "manifest.json").read_bytes()
    assert len(files) > 40 and {"hand.png", "checklist.html", "hand.step", "bom.csv"} <= set(files)


@pytest.mark.parametrize("which", ["paper_set", "child_set"])
def test_handcad_check_passes_on_a_fresh_set(which, request, capsys):
    """`handcad check DIR` re-verifies a published set: hashes, then every check, each with its figure."""
    from handcad.cli import main
    folder = request.getfixturevalue(which)
    assert main(["check", str(folder)]) == 0
    out = capsys.readouterr().out
    checks = manifest(folder)["checks"]
    n, n_open = checks["n_checks"], checks["n_open"]        # open: failed rows a known gap covers (check/gaps.py)
    assert f"{n} checks: {n - n_open} passed, 0 failed" in out                           # export's count
    assert len(out.splitlines()) < 10                                                    # a summary
    assert main(["check", str(folder), "--all", "--no-motion"]) == 0
    assert re.search(r"^(\d+) passed, 0 failed", capsys.readouterr().out, re.M)
    assert checks["ok"] and checks["n_failed"] == 0 and checks["n_checks"] > 300
    names = {c["name"] for c in checks["checks"]}
    assert {"manifold", "wall_thickness", "bed_fit", "contact_clearance", "motion_collision", "finger_gap",
            "pinch", "grasp_size"} <= names
    assert all(c["figure"] is not None or c["name"] in ("static_overlap",) for c in checks["checks"]
               if c["name"] in ("pinch", "grasp_size", "wall_thickness"))
