"""The tendon checks: route, bend radius and guide support, wrap, length over abduction and the other digits'
motions, anchors and tensioner; on the stand-in of fixtures_assembly and on records of their own."""
from __future__ import annotations

import copy
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fixtures_assembly as FA  # noqa: E402
import fixtures_check as FX  # noqa: E402

from handcad.check import cable as C  # noqa: E402
from handcad.check.limits import Limits  # noqa: E402
from handcad.check.model import Model, load_model  # noqa: E402
from handcad.check.record import read_assembly  # noqa: E402
from handcad.check.tendons import length_checks, tendon_checks, wrap_check  # noqa: E402
from handcad.core.catalogue import printer_profile  # noqa: E402
from handcad.design import poses as design_poses  # noqa: E402
from handcad.design import schema as D  # noqa: E402

pytestmark = pytest.mark.slow
LIMITS = Limits()


@pytest.fixture(scope="module")
def model(assembly_set):
    out = assembly_set[0]
    return load_model(out, json.loads((out / "manifest.json").read_text()))


def checks(model, edit=None, poses=None):
    raw = copy.deepcopy(model.assembly)
    if edit:
        edit(raw["tendons"][0])
    return tendon_checks(model, read_assembly(raw), LIMITS, poses or FA.Assembly(raw))


def failed(rep, name):
    return [r for r in rep.results if r.name == name and not r.ok]


def tendon(points, bodies, **kw):
    raw = {"root": "palm", "tendons": [{"id": kw.pop("id", "thumb_flexion"), "servo": kw.pop("servo", "thumb_flexion"),
                                        "cable_d_mm": 0.5, "mu": kw.pop("mu", 0.25), "mu_source": "test",
                                        "points": [{"p": list(map(float, p)), "body": b} for p, b in zip(points, bodies)],
                                        **kw}]}
    return read_assembly(raw).tendons[0]


def test_fillet_is_tangent_to_both_runs():
    f = C.fillet([0, 0, 0], [10, 0, 0], [10, 10, 0], 2.0)
    assert np.allclose(f.t_in, [8, 0, 0]) and np.allclose(f.t_out, [10, 2, 0]) and np.allclose(f.centre, [8, 2, 0])
    assert np.allclose(np.linalg.norm(f.arc - f.centre, axis=1), 2.0) and f.fits
    line, _ = C.path([[0, 0, 0], [10, 0, 0], [10, 10, 0]], [None, 2.0, None])
    assert C.length(line) == pytest.approx(16 + math.pi, abs=1e-3)
    assert not C.fillet([0, 0, 0], [1, 0, 0], [1, 10, 0], 2.0).fits           # 2 mm tangent on a 1 mm run


def test_standin_tendon_passes(model):
    rep = checks(model)
    assert rep.ok, rep.table()
    assert {r.name for r in rep.results} == {"tendon_route", "bend_radius", "bend_support", "tendon_wrap",
                                            "tendon_length_poses", "tendon_anchor", "tensioner_travel"}
    info = rep.info["tendons"]["index"]
    assert info["capstan_factor"] == pytest.approx(math.exp(0.25 * math.radians(info["wrap_deg"])))


def test_sharp_guide_fails_bend_radius(model):
    rep = checks(model, lambda t: t["points"][1]["guide"].update(radius_mm=0.5))
    bad = failed(rep, "bend_radius")
    assert bad and bad[0].figure == 0.5 and bad[0].limit == pytest.approx(1.5) and bad[0].parts == ("index", "palm_back")


def test_turn_without_a_guide_fails_bend_radius(model):
    rep = checks(model, lambda t: t["points"][1].update(guide=None))
    bad = failed(rep, "bend_radius")
    assert bad and "no guide" in bad[0].note


def test_guide_that_is_not_under_the_cable_fails_bend_support(model):
    rep = checks(model, lambda t: t["points"][1]["guide"].update(part="palm_front"))
    assert [r.parts for r in failed(rep, "bend_support")] == [("index", "palm_front")]


def test_route_through_a_part_fails(model):
    def through(t):
        p = np.array(t["points"][2]["p"])
        t["points"][2]["p"] = (p + [2.5, 0, 0]).tolist()              # out of its channel, through the palm's pad
    bad = failed(checks(model, through), "tendon_route")
    assert bad and "palm_back" in bad[0].parts and bad[0].figure > LIMITS.tolerances.collision_mm3


def test_missing_and_blocked_anchors(model):
    rep = checks(model, lambda t: t.update(anchor_tip=None))
    assert [r.note for r in failed(rep, "tendon_anchor")] == ["no tip anchor"]

    def solid(t):
        a = t["anchor_pulley"]
        a["b"] = (np.array(a["a"]) + [0, 0, 3.0]).tolist()              # off the hole, into the pulley's body
    assert [r.parts for r in failed(checks(model, solid), "tendon_anchor")] == [("index", "pulley_index")]


def test_tensioner_without_travel_fails(model):
    bad = failed(checks(model, lambda t: t["tensioner"].update(need_mm=6.0)), "tensioner_travel")
    assert bad and bad[0].figure == 5.0 and bad[0].limit == 6.0
    bad = failed(checks(model, lambda t: t["tensioner"].update(travel_mm=8.0, need_mm=3.0)), "tensioner_travel")
    assert bad and "blocked" in bad[0].note
    assert failed(checks(model, lambda t: t.update(tensioner=None)), "tensioner_travel")


def test_wrap_over_the_capstan_limit():
    sq = [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0], [0, 0.5, 0]]            # three right angles
    r = wrap_check(tendon(sq, ["palm"] * 5), LIMITS).results[0]
    assert not r.ok and r.figure == pytest.approx(math.exp(0.25 * 3 * math.pi / 2)) and r.limit == 2.5
    assert "270.0 deg" in r.note
    assert wrap_check(tendon(sq[:3], ["palm"] * 3), LIMITS).results[0].ok


def _thumb_model():
    return Model(design=D.paper_design(), parts={}, contacts={}, printer=printer_profile(None))


@pytest.mark.parametrize("offset, ok", [(0.0, True), (16.5, False)])
def test_thumb_cable_off_the_abduction_axis_changes_length(offset, ok):
    """The thumb's flexion cable runs from the palm into the thumb base on the abduction axis (world z through
    the thumb base): abducting leaves its length alone; 16.5 mm off the axis (issue 13) it changes."""
    d = D.paper_design()
    fake = FX.FakeAssembly()
    pts = FX._thumb_geometry(d)[0]
    p = [np.array([offset, 0.0, -30.0]), np.array([offset, 0.0, 2.0]), (pts[1] + pts[2]) / 2, pts[3] - [0, 0, 5]]
    t = tendon(p, ["palm", "thumb_base", "thumb_link1", "thumb_link2"], abduction_invariant=True)
    rep = length_checks(t, _thumb_model(), LIMITS, fake)
    r = [x for x in rep.results if x.name == "tendon_length_abduction"][0]
    assert r.ok is ok and (r.figure < 1e-6 if ok else r.figure > 1.0), r
    assert "9 abductions" in r.note
    assert [x.ok for x in rep.results if x.name == "tendon_length_poses"] == [True]   # the fingers do not move it


def test_route_through_another_finger_couples_it():
    """An index tendon with a point on the middle finger's link changes length when the middle finger closes."""
    d = D.paper_design()
    from handcad.design import kinematics as K
    bi, bm = K.finger_bases(d)["index"], K.finger_bases(d)["middle"]
    t = tendon([bi - [0, 0, 40], bm + [0, 0, 10], bi + [0, 0, 30]], ["palm", "middle_link1", "index_link1"],
               id="index", servo="index")
    rep = length_checks(t, _thumb_model(), LIMITS, design_poses)
    bad = failed(rep, "tendon_length_poses")
    assert bad and "middle closed" in bad[0].note


def test_the_v1_thumb_cables_length_over_abduction_is_measured():
    """``tendon_length_abduction`` on a v1 set: the free run from the thumb cable's last palm guide to its
    entry into the metacarpal, the entry moving with the thumb over its abduction range. Hand calculation: an
    entry 10 mm off the abduction axis, the guide 30 mm off it in line at the open abduction: 20 mm open,
    sqrt(30^2 + 10^2 - 2 x 30 x 10 cos 45 deg) at the range's ends (+-45 deg): span 3.995 mm. An entry on the
    axis (the fix issue 13 asks for) keeps the length: span 0."""
    import math

    import numpy as np

    from handcad.check.mating import abduction_span
    from handcad.design import schema as D
    d = D.paper_design()
    for th in (0.3, 2.0):
        e = np.array([10 * math.cos(th), 10 * math.sin(th), 5.0])
        g = 3.0 * e * np.array([1.0, 1.0, 0.0]) + np.array([0.0, 0.0, 5.0])
        lo, hi, n, span = abduction_span(d, g, e, 9)
        assert (lo, hi, n) == (pytest.approx(20.0), pytest.approx(math.sqrt(1000 - 600 * math.cos(math.pi / 4))), 9)
        assert span == pytest.approx(3.995, abs=1e-3)
    assert abduction_span(d, [40.0, -7.0, 3.0], [0.0, 0.0, 6.0], 9)[3] == pytest.approx(0.0, abs=1e-9)


def test_the_paper_sets_thumb_cable_keeps_its_length_over_abduction(paper_set):
    """The v1 thumb cable comes down the abduction axis into the chimney's mouth (parts.thumb.Root): its
    free run from the palm's guide keeps its length over the abduction range (it was 8.3 mm with the entry on
    the metacarpal's palmar face, 16 mm off the axis)."""
    from handcad.check.run import check_folder
    rep = check_folder(paper_set, motion=False)
    row = next(r for r in rep.results if r.name == "tendon_length_abduction")
    assert row.ok and not row.gap and row.figure < 1e-6, row


def test_the_thumb_cables_last_run_is_checked_against_the_moving_thumb(paper_set):
    """``cable_route_thumb_motion``: the thumb cable's run from its palm guide onto the chimney's mouth is clear
    of the thumb's parts at every abduction, open and closed (paper set: 0 mm3). Broken input: a guide moved out
    along the azimuth the metacarpal reaches at the end of its abduction range (-45 deg), a little above the
    mouth: the metacarpal, abducted there, lies across the run (it passes the open-pose check)."""
    from handcad.check.limits import Limits
    from handcad.check.mating import cable_route_checks
    from handcad.check.model import load_model
    model = load_model(paper_set, json.loads((paper_set / "manifest.json").read_text()))
    rows = [r for r in cable_route_checks(model, Limits()).results if r.name == "cable_route_thumb_motion"]
    assert len(rows) == 1 and rows[0].ok and rows[0].figure == 0.0, rows
    pl = model.parts["palm_lower"]
    route = next(r for r in pl.meta["cable_routes"] if r["servo"] == "thumb_flexion")
    e = np.asarray(route["points"][-1], float)
    a = math.radians(-45.0)
    bad = copy.deepcopy(route)
    bad["points"] = [[30 * math.cos(a), 30 * math.sin(a), e[2] + 4.0], e.tolist()]
    pl.meta["cable_routes"] = [bad]
    rep = cable_route_checks(model, Limits())
    row = next(r for r in rep.results if r.name == "cable_route_thumb_motion")
    assert not row.ok and row.figure > 1.0 and "thumb_link1" in row.note, row
