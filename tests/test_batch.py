"""Issue 12, item 2: ``handcad batch`` (rows on dask.distributed, summary.csv, re-runs skip)."""
import csv

import pytest

from clitools import one_error_line, run
from handcad.batch.rows import read_rows
from handcad.batch.run import COLUMNS


def _csv(path, text):
    path.write_text(text)
    return path


def test_rows_are_validated_one_by_one(tmp_path):
    rows = read_rows(_csv(tmp_path / "h.csv", "name,hand_length_mm,hand_breadth_mm,seed,side\n"
                          "anna,189,84,,\n2x,189,84,0,right\nbig,300,130,0,\nanna,189,84,1,\n"
                          "lefty,189,84,0,Left\nodd,abc,84,0,\nneg,189,84,-1,\n\nwide,189,84,0,right,extra\nup,189,84,0,up\n"))
    by = {r.line: r for r in rows}
    assert by[2].inputs == {"name": "anna", "hand_length_mm": 189.0, "hand_breadth_mm": 84.0, "seed": 0,
                            "side": "right", "budget_scale": 1.0}
    assert "name = '2x': must start with a letter" in by[3].error
    assert by[4].error.startswith("hand_length_mm = 300.0: outside the supported range 120..220 mm")
    assert "already used on line 2" in by[5].error
    assert by[6].inputs["side"] == "left" and not by[6].error             # a left hand (case ignored)
    assert "seed = '-1'" in by[8].error and "side = 'up': must be one of right, left" in by[11].error
    assert "hand_length_mm = 'abc'" in by[7].error
    assert "fields = 6: must be 5" in by[10].error
    assert 9 not in by                                      # a blank line is no row


@pytest.mark.parametrize("text,needle", [
    ("", "must start with a header line"),
    ("name,length\nanna,189\n", "hand_length_mm is missing"),
    ("name,hand_length_mm,hand_breadth_mm,colour\n", "colour is unknown"),
    ("name,hand_length_mm,hand_breadth_mm\n", "holds no rows"),
])
def test_an_unusable_list_is_refused_whole(tmp_path, text, needle):
    r = run("batch", _csv(tmp_path / "h.csv", text), "--out", tmp_path / "out")
    one_error_line(r, 2, needle)
    assert not (tmp_path / "out").exists()


def test_batch_out_checked_before_any_work(tmp_path):
    (tmp_path / "f").write_text("x")
    r = run("batch", _csv(tmp_path / "h.csv", "name,hand_length_mm,hand_breadth_mm\na,189,84\n"),
            "--out", tmp_path / "f" / "clinic")
    one_error_line(r, 2, "out = ", "is a file, not a folder")


def _summary(folder):
    with open(folder / "summary.csv", newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.slow
@pytest.mark.long
def test_three_rows_one_invalid(tmp_path):
    """Two rows the current geometry builds (the adult profile's size) and one outside the range, at the quick
    budget (0.3: the rows' optimizations are not what is tested; the README's batch runs the full budget)."""
    hands = _csv(tmp_path / "hands.csv", "name,hand_length_mm,hand_breadth_mm,seed\n"
                 "anna,189,84,0\nbad,189,60,0\nben,189,84,0\n")
    out = tmp_path / "clinic"
    r = run("batch", hands, "--out", out, "--workers", 2, "--budget-scale", 0.3, timeout=900)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    rows = _summary(out)
    assert [x["name"] for x in rows] == ["anna", "bad", "ben"] and list(rows[0]) == list(COLUMNS)
    assert [x["status"] for x in rows] == ["ok", "failed", "ok"]
    assert rows[1]["reason"].startswith("hand_breadth_mm = 60.0: outside the supported range 75.6..94.5 mm")
    for x in (rows[0], rows[2]):
        assert float(x["J"]) > 0 and float(x["d_max_obj_mm"]) > 0 and float(x["hand_mass_g"]) > 100
        assert float(x["cost_usd"]) > 10 and float(x["wall_s"]) > 0
    assert sorted(p.name for p in out.iterdir()) == ["anna", "ben", "summary.csv"]       # nothing half-written
    for name in ("anna", "ben"):
        c = run("check", out / name)
        assert c.returncode == 0, c.stdout[-3000:] + c.stderr
    assert (out / "anna" / "opt.json").read_bytes() == (out / "ben" / "opt.json").read_bytes().replace(b'"ben"', b'"anna"')
    # a re-run skips the complete rows (no worker is started) and still reports the invalid one
    again = run("batch", hands, "--out", out, "--budget-scale", 0.3)
    assert again.returncode == 1 and again.seconds < 60
    assert [x["status"] for x in _summary(out)] == ["skipped", "failed", "skipped"]
    assert [x["J"] for x in _summary(out)] == [x["J"] for x in rows]
    # other inputs, or a damaged folder: the row is not complete (it would be made again)
    from handcad.batch.task import complete
    inputs = read_rows(hands, 0.3)[0].inputs
    assert complete(out / "anna", inputs) is not None
    assert complete(out / "anna", {**inputs, "seed": 1}) is None
    assert complete(out / "anna", {**inputs, "budget_scale": 0.5}) is None
    (out / "anna" / "bom.csv").write_text("edited")
    assert complete(out / "anna", inputs) is None
