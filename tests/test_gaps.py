"""handcad.check.gaps: a known gap covers only its check and its parts, and a set with an assembly record only when
it says record = true."""
from handcad.check.gaps import known_gaps, mark_gaps
from handcad.check.report import Report, gap_lines

GAPS = known_gaps({"gap": [{"check": "overhang", "parts": ["palm_*"], "issue": 14, "why": "supports"},
                           {"check": "assembly", "parts": [], "issue": 13, "why": "no record"}]})


def _report():
    rep = Report()
    rep.add("overhang", ("palm_lower",), False, 12.0, 0.0, "mm2")
    rep.add("overhang", ("link_a",), False, 3.0, 0.0, "mm2")          # not a listed part: stays a failure
    rep.add("wall_thickness", ("palm_lower",), False, 0.2, 0.8, "mm")  # not a listed check: stays a failure
    rep.add("assembly", (), False, None, "a record", "", "no assembly record")
    rep.add("overhang", ("palm_upper",), True, 0.0, 0.0, "mm2")
    return rep


def test_gap_covers_only_its_check_and_parts():
    rep = _report()
    mark_gaps(rep, has_record=False, gaps=GAPS)
    assert [(r.name, r.parts) for r in rep.open_gaps()] == [("overhang", ("palm_lower",)), ("assembly", ())]
    assert [(r.name, r.parts) for r in rep.failures()] == [("overhang", ("link_a",)), ("wall_thickness", ("palm_lower",))]
    assert not rep.ok
    d = rep.to_dict()
    assert d["n_failed"] == 2 and d["n_open"] == 2
    assert "2 failed, 2 open" in rep.table()


def test_only_gaps_left_is_ok_but_not_passed():
    rep = Report()
    rep.add("overhang", ("palm_lower",), False, 12.0, 0.0, "mm2")
    rep.add("overhang", ("palm_upper",), True, 0.0, 0.0, "mm2")
    mark_gaps(rep, has_record=False, gaps=GAPS)
    assert rep.ok and rep.to_dict()["n_open"] == 1
    assert "1 passed, 0 failed, 1 open" in rep.table()
    (line,) = gap_lines(rep.results)
    assert "palm_lower 12 mm2" in line and "issue 14" in line


def test_no_gap_for_a_set_with_an_assembly_record_unless_it_says_record():
    rep = _report()
    mark_gaps(rep, has_record=True, gaps=GAPS)
    assert not rep.open_gaps() and len(rep.failures()) == 4
    rep = _report()
    mark_gaps(rep, has_record=True, gaps=known_gaps({"gap": [{"check": "overhang", "parts": ["palm_*"], "issue": 14,
                                                             "why": "supports", "record": True}]}))
    assert [(r.name, r.parts) for r in rep.open_gaps()] == [("overhang", ("palm_lower",))] and len(rep.failures()) == 3


def test_shipped_gaps_name_their_issue():
    gaps = known_gaps()
    assert gaps and all(g.issue in (13, 14) and g.why for g in gaps)
