"""The checklist's assembly section (handcad.export.guide, from the assembly record of handcad.parts.record), on
the v2 paper set exported once per run: it renders in headless Chromium; every manifest part is in exactly one
step; every BOM item is used by the steps, none left over and none counted twice (a screw size used in several
steps is listed in each with its count: the counts sum to the BOM's quantity; a tendon's line, the PET sheet, the
servos, the controller and the supply each in one step); each step's picture is a PNG drawn from the set's own
meshes (the exploded parts are the real parts, moved along the step's direction only)."""
import base64
import io
import json
from html.parser import HTMLParser

import numpy as np
import pytest

pytest.importorskip("cadquery")

from test_outputs import chromium, needs_chromium  # noqa: E402

from handcad.core.catalogue import load_hardware  # noqa: E402
from handcad.export import bom as B  # noqa: E402
from handcad.export import calibration as CAL  # noqa: E402
from handcad.export import guide  # noqa: E402


class _Steps(HTMLParser):
    def __init__(self):
        super().__init__()
        self.steps, self.cur = [], None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "data-step" in a:
            self.cur = {"id": a["data-step"], "parts": [], "bought": [], "img": None}
            self.steps.append(self.cur)
        elif self.cur is not None and "data-step-part" in a:
            self.cur["parts"].append(a["data-step-part"])
        elif self.cur is not None and "data-bought" in a:
            self.cur["bought"].append((a["data-bought"], float(a["data-qty"])))
        elif self.cur is not None and tag == "img":
            self.cur["img"] = a["src"]


def _bom_rows(design, parts):
    """The BOM's rows of the set (items and quantities; the masses need no real mesh figures here)."""
    stats = {n: {"volume_mm3": 1000.0, "area_mm2": 100.0} for n in parts}
    return B.build(list(parts.values()), stats, load_hardware(), CAL.tendon_lengths_mm(design, list(parts.values())))


@needs_chromium
def test_the_assembly_section_holds_every_part_once_and_every_bom_item(v2_paper_set, tmp_path):
    design, parts, out = v2_paper_set
    r = chromium(tmp_path, "--dump-dom", (out / "checklist.html").as_uri())
    assert r.returncode == 0, r.stderr[-2000:]
    p = _Steps()
    p.feed(r.stdout)
    manifest = json.loads((out / "manifest.json").read_text())
    assert [s["id"] for s in p.steps] == [s["id"] for s in manifest["assembly"]["steps"]] and len(p.steps) >= 20
    seen = [n for s in p.steps for n in s["parts"]]
    assert sorted(seen) == sorted(e["name"] for e in manifest["parts"])          # each part in exactly one step
    used = {}
    for s in p.steps:
        for key, q in s["bought"]:
            used.setdefault(key, []).append(q)
    for row in _bom_rows(design, parts):
        if row.kind == "printed":
            continue
        assert row.key in used, row.item
        if row.key.startswith(("tendon:", "sheet:")):
            assert used[row.key] == [1.0], row.item          # one line, one sheet, in one step
        else:
            assert sum(used[row.key]) == pytest.approx(row.quantity), (row.item, used[row.key])
    assert set(used) <= {row.key for row in _bom_rows(design, parts)}                 # nothing the BOM lacks
    from PIL import Image
    for s in p.steps:
        if not s["parts"]:
            continue
        assert s["img"] and s["img"].startswith("data:image/png;base64,"), s["id"]
        im = Image.open(io.BytesIO(base64.b64decode(s["img"].split(",", 1)[1])))
        assert im.format == "PNG" and im.size == guide.PICTURE_PX
        a = np.asarray(im.convert("L"))
        assert (a < 200).mean() > 0.01, s["id"]                                        # something is drawn


def test_the_exploded_parts_are_the_real_parts_moved_along_the_step(v2_paper_set):
    """Each picture's meshes are the set's own, only translated: along the step's direction (and, for a finger
    going into its socket, apart along the digit's dorsal axis); the context is drawn where it sits."""
    from handcad.check.model import load_model
    _, parts, out = v2_paper_set
    manifest = json.loads((out / "manifest.json").read_text())
    model = load_model(out, manifest)
    meshes = {n: g.mesh_world for n, g in model.parts.items() if g.mesh_world is not None}
    mats = {e["name"]: e["material"] for e in manifest["parts"]}
    plans = guide.plan_pictures(manifest["assembly"], manifest["side"])
    assert {p["id"] for p in plans} == {s["id"] for s in manifest["assembly"]["steps"] if s["parts"]}
    for plan in plans:
        items = guide.exploded_items(plan, meshes, mats)
        shown = [n for n in plan["context"] if n in meshes] + [n for n in plan["parts"] + plan["carried"] if n in meshes]
        assert len(items) == len(shown)
        for (m, _), n in zip(items, shown):
            ref = meshes[n]
            assert len(m.vertices) == len(ref.vertices) and m.volume == pytest.approx(ref.volume, rel=1e-9)
            d = np.asarray(m.vertices) - np.asarray(ref.vertices)
            assert np.allclose(d, d[0], atol=1e-6)                                      # a translation
            if n in plan["context"]:
                assert np.allclose(d[0], 0.0)
            elif plan["spread"] is None:
                u = plan["direction"] / np.linalg.norm(plan["direction"])
                assert np.linalg.norm(d[0] - (d[0] @ u) * u) < 1e-6                     # along the direction
        assert shown


def test_a_set_without_a_record_says_so(paper_set):
    text = (paper_set / "checklist.html").read_text()
    assert "<h2>Assembly</h2>" in text and "no assembly record" in text and "data-step=" not in text
