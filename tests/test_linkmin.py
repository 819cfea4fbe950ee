"""Issue 12: the optimizer returns only finger links the printed parts can make (design/linkmin.py's rule),
over the whole supported range, instead of a late refusal at export (the smallest corner, 120 x 48 mm, was
refused with fingers.pinky.l2 = 18.016 mm: must exceed 18.05 mm)."""
import numpy as np
import pytest

from handcad.core.errors import InputError
from handcad.design.linkmin import LINK_MARGIN_MM, shortest_links
from handcad.design.profile import FINGERS, from_measurements, supported_range
from handcad.optimize.cem import cem
from handcad.optimize.run import optimize

(L_LO, L_HI), (R_LO, R_HI) = supported_range()["hand_length_mm"], supported_range()["breadth_ratio"]


def test_cem_keeps_to_its_lower_bound():
    """The optimum (0.1, 0.7) lies under the bound 0.4 in its first dimension: the bounded search ends on it."""
    res = cem(lambda W: -np.sum((W - [0.1, 0.7]) ** 2, axis=1), 2, np.random.default_rng(1), lower=[0.4, 0.0])
    assert res.w_best[0] == pytest.approx(0.4, abs=1e-9) and res.w_best[1] == pytest.approx(0.7, abs=0.02)


def test_parts_refuse_what_the_rule_refuses():
    """The broken input: a hand-written design with a pinky distal link under the rule is refused at the parts
    stage, naming the field, by the same rule the optimizer bounds with."""
    from handcad.design import schema as D
    from handcad.parts.finger import finger_geometries
    from handcad.parts.params import PartParams
    from handcad.core.catalogue import load_hardware
    d = D.paper_design()
    need2 = shortest_links(d.joint_ranges.finger_proximal[1], d.joint_ranges.finger_distal[1])[1]
    short = d.with_(fingers={**d.fingers, "pinky": D.FingerLinks(l1=d.fingers["pinky"].l1, l2=need2 - 0.01)})
    with pytest.raises(InputError, match="fingers.pinky.l2"):
        finger_geometries(short, PartParams(), load_hardware())


@pytest.mark.parametrize("length", np.linspace(L_LO, L_HI, 6).round(1).tolist())
@pytest.mark.parametrize("ratio", [R_LO, R_HI])
def test_every_optimized_link_is_buildable(length, ratio):
    """A sweep of the supported range (6 lengths x both breadth edges, the quick budget): every finger link
    the optimizer returns is at least the shortest buildable plus the margin."""
    d = optimize(from_measurements(length, ratio * length, name="sweep"), seed=0, budget_scale=0.3)
    need = shortest_links(d.joint_ranges.finger_proximal[1], d.joint_ranges.finger_distal[1])
    for f in FINGERS:
        assert d.fingers[f].l1 >= need[0] + LINK_MARGIN_MM - 1e-9, (f, d.fingers[f])
        assert d.fingers[f].l2 >= need[1] + LINK_MARGIN_MM - 1e-9, (f, d.fingers[f])
