import numpy as np
import pytest

from handcad.design import objective as H
from handcad.design import schema as D
from handcad.design.context import context_of, evaluate_report
from handcad.design.profile import FINGERS, known_profiles, load_profile
from handcad.optimize.cem import cem
from handcad.optimize.fingers import finger_objective, optimize_finger
from handcad.optimize.ga import GASettings, ga
from handcad.optimize.run import optimize

TABLE_III_L1_MM = {"index": 48.0, "middle": 51.0, "ring": 49.0, "pinky": 39.0}


def test_cem_finds_a_known_maximum():
    target = np.array([0.3, 0.7])
    res = cem(lambda W: -np.sum((W - target) ** 2, axis=1), 2, np.random.default_rng(1))
    assert res.w_best == pytest.approx(target, abs=0.02)


def test_ga_finds_a_known_maximum():
    target = np.full(4, 0.6)
    rng = np.random.default_rng(2)
    res = ga(lambda U: -np.sum((U - target) ** 2, axis=1), lambda U: np.ones(len(U), bool),
             rng.random((30, 4)), rng, GASettings(n_iter=60))
    assert res.u_best == pytest.approx(target, abs=0.05)
    assert np.all(np.diff(np.maximum.accumulate(res.history)) >= 0)


def test_eq1_robot_equal_to_human_total_beats_shorter():
    prof = load_profile("adult")
    obj = finger_objective(prof.fingers["middle"], prof.human_ranges, prof.ranges)
    J = obj(np.array([[0.58, 0.42], [0.50, 0.35], [0.7, 0.5]]))
    assert J[0] > J[1] and J[0] > J[2]
    assert obj.human.area > 0 and obj.human.is_valid


@pytest.mark.parametrize("finger", FINGERS)
def test_adult_2d_optimum(finger):
    """l1 + l2 = human proximal+middle+distal within 0.5 mm; l1 within 3 mm of Table III."""
    prof = load_profile("adult")
    l1, l2, J, _ = optimize_finger(prof.fingers[finger], prof.human_ranges, prof.ranges, np.random.default_rng([0, 1, FINGERS.index(finger)]))
    assert l1 + l2 == pytest.approx(prof.fingers[finger].length, abs=0.5)
    assert l1 == pytest.approx(TABLE_III_L1_MM[finger], abs=3.0)


def test_adult_design_beats_the_paper(adult_design):
    rep = evaluate_report(adult_design)
    paper = evaluate_report(D.paper_design())
    assert all(c["ok"] for c in rep["constraints"].values())
    assert all(b["ok"] for b in rep["bounds"].values())
    assert rep["J"] >= paper["J"]
    assert adult_design.objective["J"] == pytest.approx(rep["J"])
    assert adult_design.optimizer["seed"] == 0 and adult_design.optimizer["hand_picked_member"]


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_other_seeds_valid_and_at_least_the_paper(seed):
    d = optimize(load_profile("adult"), seed=seed)
    rep = evaluate_report(d)
    assert all(c["ok"] for c in rep["constraints"].values())
    assert all(b["ok"] for b in rep["bounds"].values())
    assert rep["J"] >= evaluate_report(D.paper_design())["J"]


@pytest.mark.parametrize("name", [n for n in known_profiles() if n != "adult"])
def test_every_profile_optimizes_to_a_valid_scaled_design(name, adult_design, quick_designs):
    prof = load_profile(name)
    d = quick_designs[name]
    rep = evaluate_report(d)
    assert all(c["ok"] for c in rep["constraints"].values()), rep["constraints"]
    assert all(b["ok"] for b in rep["bounds"].values())
    assert rep["J"] > 0
    for f in FINGERS:
        total = d.fingers[f].l1 + d.fingers[f].l2
        ref = adult_design.fingers[f].l1 + adult_design.fingers[f].l2
        assert total == pytest.approx(prof.length_scale * ref, rel=0.01)
    lo, hi = prof.palm_height_mm
    from handcad.design import kinematics as K
    assert all(lo <= K.finger_bases(d)[f][2] <= hi for f in ("index", "middle", "ring"))


def test_same_seed_same_design_in_process(adult_design):
    from handcad.parts.buildable import refusal
    again = optimize(load_profile("adult"), seed=0, accept=refusal)
    assert D.dumps(again) == D.dumps(adult_design)


def test_infeasible_bounds_are_reported():
    prof = load_profile("adult")
    ctx = context_of(D.paper_design())
    B = H.bounds_array({**prof.ga_bounds, "rz": (1.0, 2.0), "dz": (0.0, 1.0)})   # palm height impossible
    from handcad.core.errors import HandcadError
    with pytest.raises(HandcadError, match="no feasible"):
        H.sample_feasible(5, B, ctx, np.random.default_rng(0), batch=256, max_batches=3)
