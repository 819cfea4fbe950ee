"""Issue 12, item 5: CI builds AND fully checks (the export's checks, then ``handcad check``) the smallest
and the largest corner of the supported range and one interior point.

Every corner builds since the optimizer's repair step (``optimize(..., accept=refusal)``, what the commands
run): at the smallest, 120 x 48 mm, the GA's four best distinct members were refused by the parts layout
(three "cable holes", one finger too narrow for its screws) and the fifth builds; its narrow strips then met
the stiffness ratio only once the PET relief was sized by the stiffness model (parts/finger.py ``pet_relief``).
"""
import pytest

from handcad.design.profile import from_measurements, supported_range

(L_LO, L_HI), (R_LO, R_HI) = supported_range()["hand_length_mm"], supported_range()["breadth_ratio"]


def _build_and_check(tmp_path, design):
    from handcad.check.run import check_folder
    from handcad.export.folder import export_set
    from handcad.export.writers import DEFAULT_WRITERS

    out = tmp_path / design.name
    m = export_set(design, out, writers=DEFAULT_WRITERS)            # refuses a set whose checks fail
    assert m["checks"]["ok"] and m["checks"]["n_checks"] > 300
    rep = check_folder(out)
    assert rep.ok, [f"{r.name} {r.parts}: {r.figure} (limit {r.limit})" for r in rep.failures()]


@pytest.mark.slow
@pytest.mark.long
@pytest.mark.parametrize("length,breadth", [
    pytest.param(L_LO, R_LO * L_LO, id="smallest"),
    pytest.param(L_HI, R_HI * L_HI, id="largest"),
    # the short, wide corner: its palm_lower was not closed (a wall skin column ending on the top face, and a
    # cone pocket's tip meshed with a degenerate triangle), then thin (a web between two skin columns) until fixed
    pytest.param(L_LO, R_HI * L_LO, id="short_wide"),
])
def test_corner_builds_and_checks(tmp_path, length, breadth):
    from handcad.optimize.run import optimize
    from handcad.parts.buildable import refusal
    design = optimize(from_measurements(length, breadth, name="corner"), seed=0, accept=refusal)
    _build_and_check(tmp_path, design)


@pytest.mark.slow
def test_interior_point_builds_and_checks(child_set):
    """The child profile (130 x 60 mm, ratio 0.46: inside the range), exported once for the suite."""
    from handcad.check.run import check_folder
    from handcad.design.context import profile_of
    from handcad.design import schema as D

    design = D.load(child_set / "opt.json")
    L, B = design.profile.hand_length_mm, design.profile.hand_breadth_mm
    assert L_LO < L < L_HI and R_LO < B / L < R_HI
    assert profile_of(design).name == "child"
    rep = check_folder(child_set)
    assert rep.ok, [f"{r.name} {r.parts}" for r in rep.failures()]
