"""The palm's routes record the guides they turn over (issue 13): the thumb's flexion line leaves its bore
through the front wall's radiused mouth (3 cable diameters) and turns there towards the chimney's mouth. The
recorded corner is where the taut line's runs, tangent to the mouth's arc, meet; the checks find the arc fits and
palm_lower's surface under it. Broken inputs: the guide dropped (a sharp edge) and its centre moved 1 mm."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handcad.parts.digits.thumbplan import fillet_arc, mouth_guide

pytestmark = pytest.mark.slow


def test_a_mouth_guides_corner_has_its_inscribed_arc_on_the_mouths_wall():
    """Unit: a run along a bore's axis leaving at G and turning 40 deg: the settled corner's inscribed arc (radius
    R + cable radius) is centred where the mouth's wall arc is, R + r0 off the axis and R sin(flare) inside."""
    import math
    S, G = np.array([0.0, 20.0, 0.0]), np.array([0.0, 0.0, 0.0])
    E = G + 10 * np.array([math.sin(math.radians(40)), -math.cos(math.radians(40)), 0.0])
    r0, R, flare, rc = 0.6, 1.5, 50.0, 0.25
    K, g = mouth_guide(S, G, E, r0, R, flare, rc, "palm_lower")
    c = np.asarray(g["centre"])
    assert np.allclose(c, [r0 + R, R * math.sin(math.radians(flare)), 0.0], atol=1e-4)
    arc = fillet_arc(K, K - S, E - K, R + rc)
    assert np.linalg.norm(arc.centre - c) < 1e-4 and g["radius_mm"] == R       # the record rounds to 0.1 um


def test_the_thumbs_line_turns_over_the_front_walls_radiused_mouth(v2_paper_set):
    from handcad.check.limits import Limits
    from handcad.check.model import load_model, read_manifest
    from handcad.check.record import read_assembly
    from handcad.check.tendons import bend_checks
    _, _, out = v2_paper_set
    manifest = read_manifest(out)
    thumb = next(t for t in manifest["assembly"]["tendons"] if t["id"] == "thumb")
    assert thumb["points"][1]["guide"]["part"] == "palm_lower" and thumb["points"][1]["body"] == "palm"
    rows = [r for r in manifest["checks"]["checks"] if r["name"].startswith("bend_") and "palm_lower" in r["parts"]]
    assert {r["name"] for r in rows} == {"bend_radius", "bend_support"} and all(r["ok"] for r in rows)
    model = load_model(out, manifest)
    t = next(t for t in read_assembly(manifest["assembly"]).tendons if t.id == "thumb")
    lim = Limits()
    ok = [r for r in bend_checks(t, model, lim).results if "palm_lower" in r.parts]
    assert ok and all(r.ok for r in ok)
    # broken: no guide there (a sharp edge), and the guide's centre 1 mm off
    g = t.guides[1]
    bare = dataclasses.replace(t, guides=[None if i == 1 else q for i, q in enumerate(t.guides)])
    assert any(not r.ok and "no guide" in r.note for r in bend_checks(bare, model, lim).results)
    off = dataclasses.replace(g, centre=np.asarray(g.centre) + np.array([1.0, 0.0, 0.0]))
    moved = dataclasses.replace(t, guides=[off if i == 1 else q for i, q in enumerate(t.guides)])
    assert any(not r.ok for r in bend_checks(moved, model, lim).results if r.name == "bend_radius")
