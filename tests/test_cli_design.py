"""The design commands from the outside: exit codes, one-line errors, nothing written."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from handcad.cli import main
from handcad.design import schema as D

ROOT = Path(__file__).resolve().parent.parent


def run(*args, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "handcad", *args], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=300)


@pytest.fixture()
def paper_dict():
    return json.loads(D.dumps(D.paper_design()))


def test_evaluate_paper_json():
    r = run("evaluate", "--params", "paper", "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert rep["d_max_obj_mm"] == pytest.approx(126, abs=1)
    assert set(rep["d_max_obj_mm_by_finger"]) == {"index", "middle"}
    assert set(rep["l_int_mm"]) == {"index", "middle", "ring"}
    assert rep["J"] > 0
    assert all(set(c) >= {"ok", "margin"} for c in rep["constraints"].values())


def test_evaluate_text_names_the_limiting_term(capsys):
    assert main(["evaluate", "--params", "paper"]) == 0
    out = capsys.readouterr().out
    assert "limited by palm_depth" in out and "125.6 mm" in out


def _set(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[k]
    if value is KeyError:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


BAD_DESIGNS = [
    ("missing field", "arc.rx", KeyError, "arc.rx"),
    ("unknown key", "thumb.colour", "red", "thumb.colour"),
    ("wrong type", "arc.rz", "120", "arc.rz"),
    ("negative length", "fingers.index.l1", -5.0, "fingers.index.l1"),
    ("zero length", "thumb.l_1t", 0.0, "thumb.l_1t"),
    ("wrong schema", "schema", 2, "schema"),
    ("out-of-bounds angle", "orientation.theta_2i", 200.0, "orientation.theta_2i"),
    ("constraint violated", "arc.dx", 90.0, "constraints.ring_x_negative"),
    ("palm too high", "arc.dz", 60.0, "constraints.palm_height"),
    ("bad joint range", "joint_ranges.finger_distal", [120, 0], "joint_ranges.finger_distal"),
]


@pytest.mark.parametrize("label,path,value,field", BAD_DESIGNS, ids=[b[0] for b in BAD_DESIGNS])
def test_bad_design_files(tmp_path, paper_dict, label, path, value, field):
    _set(paper_dict, path, value)
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(paper_dict))
    r = run("evaluate", "--params", str(f))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert field in lines[0]
    assert r.stdout == ""


@pytest.mark.parametrize("text,field", [
    ("", "empty"),
    ('{"schema": 1, "arc": ', "malformed JSON at line 1"),
    ('{"schema": 1, "name": "x", "arc": {"rx": NaN}}', "NaN"),
    ('{"schema": 1, "name": "x", "arc": {"rx": Infinity}}', "Infinity"),
    ("[1, 2]", "must be a JSON object"),
], ids=["empty file", "malformed JSON", "NaN", "infinity", "not an object"])
def test_unreadable_design_files(tmp_path, text, field):
    f = tmp_path / "bad.json"
    f.write_text(text)
    r = run("evaluate", "--params", str(f))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and field in r.stderr


def test_missing_design_file(tmp_path):
    r = run("evaluate", "--params", str(tmp_path / "nope.json"))
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.parametrize("args,field", [
    (["--user", "martian"], "user"),
    (["--hand-length", "5000", "--hand-breadth", "80"], "hand_length_mm"),
    (["--hand-length", "nan", "--hand-breadth", "80"], "--hand-length = 'nan'"),
    (["--hand-length", "180"], "hand_breadth_mm"),
    (["--seed", "-1"], "--seed = '-1'"),
    (["--budget-scale", "0"], "--budget-scale = '0'"),
])
def test_bad_optimize_input_writes_nothing(tmp_path, args, field):
    out = tmp_path / "opt.json"
    r = run("optimize", *args, "-o", str(out))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and field in r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_malformed_profile_toml(tmp_path):
    import shutil
    tpl = tmp_path / "templates"
    shutil.copytree(ROOT / "handcad" / "templates", tpl)
    (tpl / "users" / "broken.toml").write_text('name = "broken"\nhand_length_mm = = 3\n')
    import os
    env = {**os.environ, "HANDCAD_TEMPLATES": str(tpl)}
    out = tmp_path / "o.json"
    r = run("optimize", "--user", "broken", "-o", str(out), env=env)
    assert r.returncode == 2 and "malformed TOML" in r.stderr and "broken.toml" in r.stderr
    assert not out.exists()
    (tpl / "users" / "broken.toml").write_text('name = "broken"\nhand_length_mm = 180.0\nhand_breadth_mm = 80.0\ncolour = 1\n')
    r = run("optimize", "--user", "broken", "-o", str(out), env=env)
    assert r.returncode == 2 and "colour" in r.stderr and not out.exists()


def test_same_seed_byte_identical_across_processes(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for f in (a, b):
        r = run("optimize", "--user", "child", "--seed", "3", "--budget-scale", "0.2", "-o", str(f))
        assert r.returncode == 0, r.stderr
    assert a.read_bytes() == b.read_bytes()
    d = D.load(a)
    assert d.profile.name == "child" and d.optimizer["seed"] == 3
    # seed 7: its best member builds (seed 4's five best do not, which costs a minute of repair)
    r = run("optimize", "--user", "child", "--seed", "7", "--budget-scale", "0.2", "-o", str(b))
    assert a.read_bytes() != b.read_bytes()


def test_design_file_round_trip(tmp_path, adult_design):
    f = tmp_path / "opt.json"
    D.save(adult_design, f)
    assert D.load(f) == D.loads(D.dumps(adult_design))
    assert D.dumps(D.load(f)) == f.read_text()


def test_make_parts_default_user_is_adult_not_login_name(tmp_path):
    """`make parts` with USER from the environment (the login name) must pick the default profile."""
    r = subprocess.run(["make", "-n", "parts"], cwd=ROOT, capture_output=True, text=True, env={"USER": "root", "PATH": "/usr/bin:/bin"})
    assert "--user adult" in r.stdout
    r = subprocess.run(["make", "-n", "parts", "USER=child"], cwd=ROOT, capture_output=True, text=True)
    assert "--user child" in r.stdout and "out/child" in r.stdout


def test_an_export_refusing_a_layout_judged_design_says_what_to_do():
    """``handcad optimize`` judges the GA's members by the parts layout only; when the export's checks then refuse
    its design (small_adult seed 0 today: 11 checks), the refusal says which commands take the next member."""
    from handcad.cli.parts import layout_judged_hint
    from handcad.design import schema as D
    from handcad.export.buildable import export_accept
    from handcad.optimize.run import judge_of
    from handcad.parts.buildable import refusal
    paper = D.paper_design()
    assert layout_judged_hint(paper, "paper") is None                     # no optimizer record: nothing to add
    by_layout = paper.with_(optimizer={"buildable": {"checked_by": judge_of(refusal), "rank": 0, "refused": []}})
    hint = layout_judged_hint(by_layout, "mine.json")
    assert hint.startswith("handcad: note: mine.json") and "handcad batch" in hint and "make parts" in hint
    by_export = paper.with_(optimizer={"buildable": {"checked_by": judge_of(export_accept(None)), "rank": 2}})
    assert layout_judged_hint(by_export, "mine.json") is None            # the export's checks already judged it
