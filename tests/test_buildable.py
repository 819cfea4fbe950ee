"""Issue 12: the optimizer returns only designs the parts stage can build (a repair step, not a late refusal).

The GA keeps its best distinct members (``GAResult.ranked``); ``optimize(..., accept=refusal)`` returns the
best of them the parts stage's layout takes (:func:`handcad.parts.buildable.refusal`: the fingers' sections,
the palm plan, the wrist bay's cable holes). The broken input: at 180 x 81 mm, seed 0, the GA's best member
has no wrist-bay position whose cable holes all route ("cable holes"); the next distinct member (J 0.04 %
lower) builds.
"""
import numpy as np
import pytest

from handcad.core.errors import InputError
from handcad.design import schema as D
from handcad.design.profile import from_measurements, load_profile
from handcad.optimize.ga import GASettings, _ranked, ga
from handcad.optimize.run import optimize


def test_ranked_members_are_the_best_distinct_ones():
    rng = np.random.default_rng(0)
    f = lambda U: -np.sum((U - 0.3) ** 2, axis=1)
    s = GASettings(n_iter=20)
    res = ga(f, lambda U: np.ones(len(U), bool), rng.random((s.k, 3)), rng, s)
    assert np.array_equal(res.ranked[0], res.u_best) and res.ranked_j[0] == res.j_best
    assert np.all(np.diff(res.ranked_j) <= 0) and 1 < len(res.ranked) <= s.n_ranked
    d = np.linalg.norm(res.ranked[:, None] - res.ranked[None], axis=2)
    assert np.all(d[np.triu_indices(len(d), 1)] > s.ranked_spacing)


def test_ranking_keeps_the_first_of_a_tie_and_skips_near_ones():
    U = np.array([[0.0], [0.1], [1.0], [0.5]])
    Ur, Jr = _ranked(U, np.array([2.0, 2.0, 1.0, 1.5]), GASettings(n_ranked=3, ranked_spacing=0.3))
    assert Ur[:, 0].tolist() == [0.0, 0.5, 1.0] and Jr.tolist() == [2.0, 1.5, 1.0]


def test_the_first_member_accepted_is_returned_with_the_refusals():
    prof = load_profile("adult")
    best = optimize(prof, seed=0, budget_scale=0.1)
    seen = []

    def picky(design):
        seen.append(design.objective["J"])
        return None if len(seen) == 3 else f"no, #{len(seen) - 1}"
    d = optimize(prof, seed=0, budget_scale=0.1, accept=picky)
    b = d.optimizer["buildable"]
    assert b["rank"] == 2 and [r["reason"] for r in b["refused"]] == ["no, #0", "no, #1"]
    assert seen[0] == best.objective["J"] and seen[0] >= seen[1] >= seen[2] == d.objective["J"]
    assert b["checked_by"].endswith("picky")


def test_no_member_accepted_is_refused_naming_the_design():
    with pytest.raises(InputError, match=r"design = 'adult'.*none of the GA's \d+ best distinct designs.*#0 never"):
        optimize(load_profile("adult"), seed=0, budget_scale=0.1, accept=lambda d: "never")


@pytest.mark.slow
def test_a_design_the_bay_cannot_route_is_repaired():
    from handcad.parts.buildable import refusal
    prof = from_measurements(180.0, 81.0, name="L180_r45")
    d = optimize(prof, seed=0, accept=refusal)
    b = d.optimizer["buildable"]
    assert b["rank"] >= 1 and "cable holes" in b["refused"][0]["reason"]
    assert refusal(d) is None
    assert d.objective["J"] >= 0.99 * b["refused"][0]["J"]


@pytest.mark.slow
def test_a_thumb_that_closes_onto_the_ring_finger_is_refused_and_repaired():
    """The broken input: at 140 x 56 mm, seed 0, the GA's best member closes the thumb's tip into the ring
    finger's (9 mm3 at closing 8/10; the export's motion check refused the set). closing_refusal names the
    pair; the repaired design (J 2 % lower) closes clear."""
    from handcad.core.catalogue import load_hardware
    from handcad.parts import finger
    from handcad.parts.buildable import closing_refusal, refusal
    from handcad.parts.params import PartParams

    prof = from_measurements(140.0, 56.0, name="L140_r40")
    params, hw = PartParams(), load_hardware()
    best = optimize(prof, seed=0)
    why = closing_refusal(best, finger.finger_geometries(best, params, hw), params, hw)
    assert why is not None and "thumb_link2" in why and "ring_link2" in why and "closing" in why
    d = optimize(prof, seed=0, accept=refusal)
    assert d.optimizer["buildable"]["rank"] >= 1 and "motion_collision" in d.optimizer["buildable"]["refused"][0]["reason"]
    assert closing_refusal(d, finger.finger_geometries(d, params, hw), params, hw) is None
    assert d.objective["J"] >= 0.97 * best.objective["J"]


def test_a_design_whose_export_is_refused_gives_way_to_the_next(monkeypatch):
    """make parts and batch: the export is the last judge (export/buildable.py). A set the checks refuse
    (here a stand-in export that refuses the first design it sees) is not published; the next ranked design
    that the layout takes is exported, and its opt.json says why the first was refused."""
    from handcad.check.report import ChecksFailed, Report
    from handcad.export.buildable import export_accept
    monkeypatch.setattr("handcad.parts.buildable.refusal", lambda design: None)   # the layout takes every design

    seen = []

    def export(design):
        seen.append(design)
        if len(seen) == 1:
            rep = Report()
            rep.add("wall_thickness", ("palm_lower",), False, 0.002, 0.8, "mm")
            raise ChecksFailed(rep, "/some/machine/out/x: not written, ")
        return {"published": design.objective["J"]}
    accept = export_accept(export)
    d = optimize(load_profile("adult"), seed=0, budget_scale=0.1, accept=accept)
    b = d.optimizer["buildable"]
    assert len(seen) == 2 and d is seen[1] and accept.manifest == {"published": d.objective["J"]}
    assert b["rank"] == 1 and "wall_thickness palm_lower: 0.002" in b["refused"][-1]["reason"]
    assert "/some/machine" not in D.dumps(d)          # opt.json does not depend on the output folder


def test_a_reused_design_whose_checks_fail_points_to_redo(tmp_path, monkeypatch, capsys):
    """make parts with an OUT/opt.json of the same profile and seed exports it as it is (no repair step): when
    its checks fail, the run says that --redo optimizes again and repairs, and exits 1 (ChecksFailed)."""
    from argparse import Namespace

    from handcad.check.report import ChecksFailed, Report
    from handcad.cli import parts as cli_parts

    out = tmp_path / "child"
    out.mkdir()
    D.save(optimize(load_profile("child"), seed=0, budget_scale=0.1), out / "opt.json")

    def refused(*a, **k):
        rep = Report()
        rep.add("wall_thickness", ("palm_lower",), False, 0.002, 0.8, "mm")
        raise ChecksFailed(rep)
    monkeypatch.setattr(cli_parts, "export_set_staged", refused)
    args = Namespace(user="child", seed=0, redo=False, out=str(out), force=False, slice=False, quiet=True, side="right")
    with pytest.raises(ChecksFailed) as err:
        cli_parts.cmd_parts(args)
    assert err.value.exit_code == 1
    assert "was reused as it is; --redo" in capsys.readouterr().err
