"""Issue 12, item 3: bad input and faults, each as a user meets it.

Each test asserts one line on stderr (naming the field, then the value, then
what is allowed), no traceback, the exit code, no partial or stale file, and the
previous good output untouched. Permission cases run the command without
root's override of file permissions (``clitools.unprivileged_prefix``).
"""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from clitools import default_sigint, one_error_line, run, tree
from handcad.control.calibration_io import sample_calibration
from handcad.core import fileio
from handcad.design import schema as D


@pytest.fixture()
def paper_json(tmp_path):
    f = tmp_path / "paper.json"
    D.save(D.paper_design(), f)
    return f


@pytest.fixture()
def read_only(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    (d / "keep.txt").write_text("previous\n")
    d.chmod(0o555)
    yield d
    d.chmod(0o755)


# --- files that cannot be read ------------------------------------------------------------------

def test_unreadable_design_file(paper_json):
    paper_json.chmod(0o000)
    try:
        r = run("evaluate", "--params", paper_json, unprivileged=True)
    finally:
        paper_json.chmod(0o644)
    one_error_line(r, 2, f"params = '{paper_json}': cannot be read (Permission denied)")


def test_non_utf8_calibration(tmp_path):
    cal = tmp_path / "calibration.json"
    cal.write_bytes(b"\xff\xfe{}")
    one_error_line(run("servo", "grasp", "pinch", "--calibration", cal, "--simulate"), 2,
                   f"calibration = '{cal}': must be a UTF-8 JSON text file")
    rec = _recording(tmp_path)
    model = tmp_path / "m.json"
    assert run("emg", "train", rec, "--out", model, "--trees", 5, "--folds", 2).returncode == 0
    r = run("emg", "run", "--model", model, "--source", f"file:{rec}", "--calibration", cal, "--simulate")
    one_error_line(r, 2, f"calibration = '{cal}': must be a UTF-8 JSON text file")


def test_huge_values_are_echoed_as_a_short_prefix(tmp_path, paper_json):
    d = json.loads(paper_json.read_text())
    d["name"] = "a b" * 17_000_000                       # 51 MB
    big = tmp_path / "big.json"
    big.write_text(json.dumps(d))
    line = one_error_line(run("evaluate", "--params", big), 2, "name = 'a ba ba b", "characters)")
    assert len(line) < 600


# --- outputs that cannot be written: found before any work ----------------------------------

def test_export_into_a_read_only_folder(read_only, paper_json):
    before = tree(read_only)
    r = run("export", "--params", paper_json, "--out", read_only / "set", unprivileged=True)
    one_error_line(r, 2, f"out = '{read_only / 'set'}': cannot be written: {read_only}: Permission denied")
    assert r.seconds < 10 and tree(read_only) == before


def test_export_under_a_file(tmp_path, paper_json):
    (tmp_path / "afile").write_text("x")
    r = run("export", "--params", paper_json, "--out", tmp_path / "afile" / "sub" / "set")
    one_error_line(r, 2, "cannot be created:", "is a file, not a folder")
    assert r.seconds < 10 and (tmp_path / "afile").read_text() == "x"


def test_export_out_empty_is_named_as_given(paper_json):
    one_error_line(run("export", "--params", paper_json, "--out", ""), 2, "out = '': must be a path")


def test_parts_checks_out_before_optimizing(read_only):
    r = run("parts", "--user", "adult", "--out", read_only / "adult", unprivileged=True)
    one_error_line(r, 2, "out = ", "cannot be written")
    assert r.seconds < 10


def test_optimize_output_read_only_or_a_folder(read_only, tmp_path):
    r = run("optimize", "--user", "child", "-o", read_only / "opt.json", unprivileged=True)
    one_error_line(r, 2, f"--output = '{read_only / 'opt.json'}': cannot be written")
    assert r.seconds < 10 and tree(read_only) == {"keep.txt": b"previous\n"}
    r = run("optimize", "--user", "child", "-o", tmp_path)
    one_error_line(r, 2, f"--output = '{tmp_path}': must be a file path; this is a folder")


def _recording(tmp_path, values="1,2"):
    rec = tmp_path / "rec.csv"
    lines = ["# handcad-emg-recording v1", "# rate_hz = 50", "timestamp_s,ch1,ch2,label"]
    lines += [f"{i / 50:.2f},{values},{'rest' if (i // 25) % 2 == 0 else 'pinch'}" for i in range(200)]
    rec.write_text("\n".join(lines) + "\n")
    return rec


def test_emg_train_out_onto_a_folder(tmp_path):
    rec = _recording(tmp_path)
    (tmp_path / "models").mkdir()
    r = run("emg", "train", rec, "--out", tmp_path / "models")
    one_error_line(r, 2, f"--out = '{tmp_path / 'models'}': must be a file path; this is a folder")
    assert list((tmp_path / "models").iterdir()) == []


def test_emg_train_on_huge_samples(tmp_path):
    rec = _recording(tmp_path, values="1e308,2")
    r = run("emg", "train", rec, "--out", tmp_path / "m.json")
    one_error_line(r, 2, "line 4: ch1 = '1e308': must be a finite number within +-1e+12")
    assert not (tmp_path / "m.json").exists()


def test_emg_train_window_longer_than_any_hold(tmp_path):
    rec = _recording(tmp_path)
    r = run("emg", "train", rec, "--out", tmp_path / "m.json", "--window", 100000)
    one_error_line(r, 2, "window = 100000: must be at most 25 samples")


def test_recording_field_count_message(tmp_path):
    rec = tmp_path / "r.csv"
    rec.write_text("timestamp_s,ch1,ch2,label\n0,1,2,rest\n0.02,1,rest\n")
    one_error_line(run("emg", "train", rec, "--out", tmp_path / "m.json"), 2,
                   "line 3: fields = 3: must be 4, one per column of the header")


def test_design_message_names_field_value_range_with_the_file_first(tmp_path, paper_json):
    d = json.loads(paper_json.read_text())
    d["fingers"]["index"]["l1"] = -5
    f = tmp_path / "neg_len.json"
    f.write_text(json.dumps(d))
    line = one_error_line(run("evaluate", "--params", f), 2)
    assert line == f"handcad: error: {f}: fingers.index.l1 = -5: must be a positive length in mm, 0.001..400"


# --- numeric options ---------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["nan", "inf", "0", "-1"])
def test_servo_timeout_must_be_finite_and_positive(tmp_path, value):
    cal = tmp_path / "c.json"
    cal.write_text(json.dumps(sample_calibration()))
    r = run("servo", "grasp", "pinch", "--calibration", cal, "--simulate", "--timeout", value)
    one_error_line(r, 2, f"--timeout = '{value}': must be a finite number > 0")


def _options(parser=None, where="handcad"):
    """(command, action) of every option and argument of every command."""
    import argparse

    from handcad.cli import build_parser
    for a in (parser or build_parser())._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sp in a.choices.items():
                yield from _options(sp, f"{where} {name}")
        else:
            yield where, a


def test_every_numeric_option_is_checked():
    """Every option that takes a number uses handcad.core.options (finite, with a stated range)."""
    checked = [(w, a) for w, a in _options() if a.type is not None]
    assert len(checked) > 20
    for where, a in checked:
        assert a.type in (str,) or hasattr(a.type, "checked_range"), (where, a.option_strings)


def test_help_describes_the_tool_and_every_option(capsys):
    for where, a in _options():
        assert a.help, (where, a.option_strings or a.dest)
    r = run("--help")
    assert r.returncode == 0 and "prosthetic hand" in r.stdout and "parses arguments" not in r.stdout
    assert "profiles" in r.stdout and "batch" in r.stdout
    assert run("optimize", "--help").stdout.count("wrist crease") >= 1
    v = run("--version")
    assert v.returncode == 0 and v.stdout.startswith("handcad ")


# --- emg record: validate, record into a temporary, move into place ------------------------------

def _record(out, *extra, **kw):
    return [sys.executable, "-m", "handcad", "emg", "record", "--source", "synth:1", "--out", str(out), *extra]


def test_emg_record_bad_options_never_touch_a_recording(tmp_path):
    out = tmp_path / "rec.csv"
    out.write_text("the previous recording\n")
    r = run("emg", "record", "--source", "synth:1", "--speed", "0", "--out", out, "--force", "--hold", "0.1",
            "--settle", "0.25")
    one_error_line(r, 2, "hold_s = 0.1: longer than settle_s")
    r = run("emg", "record", "--source", "synth:1", "--out", out, "--force", "--gestures", "fist")
    one_error_line(r, 2, "gesture = 'fist'")
    assert tree(tmp_path) == {"rec.csv": b"the previous recording\n"}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["INT", "TERM", "KILL"])
def test_emg_record_interrupted_keeps_the_previous_recording(tmp_path, sig):
    out = tmp_path / "rec.csv"
    out.write_text("the previous recording\n")
    p = subprocess.Popen(_record(out, "--force", "--speed", "1"), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=default_sigint)
    deadline = time.time() + 60
    while not list(tmp_path.glob(".rec.csv.tmp-*")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert out.read_text() == "the previous recording\n"
    if sig == signal.SIGKILL:                           # the leftover goes on the next run
        assert len(list(tmp_path.glob(".rec.csv.tmp-*"))) == 1
        r = run("emg", "record", "--source", "synth:1", "--speed", "0", "--out", out, "--force", "--reps", "1")
        assert r.returncode == 0, r.stderr
        assert out.read_text().startswith("# handcad-emg-recording v1")
    else:
        assert p.returncode == 130 and "Traceback" not in err and err.strip().splitlines()[-1] == "handcad: interrupted"
    assert [q.name for q in tmp_path.iterdir()] == ["rec.csv"]


# --- handcad's own temporaries, the umask ---------------------------------------------------------

def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporaries_of_a_killed_export_are_removed(tmp_path, paper_json):
    out = tmp_path / "set"
    host = fileio._host()
    stale = [tmp_path / f".set.tmp-{host}-{_dead_pid()}-0badf00d", tmp_path / f".set.old-{host}-{_dead_pid()}-0badf00d"]
    live = tmp_path / f".set.tmp-{host}-{os.getpid()}-00000000"       # a run still going: left alone
    other = tmp_path / ".notes.tmp-x-1-2"                              # not handcad's temporary of this folder
    for p in stale + [live, other]:
        p.mkdir()
        (p / "part.stl").write_bytes(b"half")
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    one_error_line(run("export", "--params", bad, "--out", out), 2, "malformed JSON")
    assert not any(p.exists() for p in stale) and live.exists() and other.exists()


def test_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        D.save(D.paper_design(), tmp_path / "opt.json")
        fileio.write_text_atomic(tmp_path / "model.json", "{}\n")
        assert (tmp_path / "opt.json").stat().st_mode & 0o777 == 0o644
        assert (tmp_path / "model.json").stat().st_mode & 0o777 == 0o644
        os.umask(0o077)
        D.save(D.paper_design(), tmp_path / "private.json")
        assert (tmp_path / "private.json").stat().st_mode & 0o777 == 0o600
    finally:
        os.umask(old)


def test_emg_model_file_follows_the_umask(tmp_path):
    rec = _recording(tmp_path)
    r = run("emg", "train", rec, "--out", tmp_path / "m.json", "--trees", 5, "--folds", 2)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "m.json").stat().st_mode & 0o777 == 0o644


# --- the design a part set is built from --------------------------------------------------------

def test_optimize_returns_the_design_as_written(adult_design, tmp_path):
    D.save(adult_design, tmp_path / "opt.json")
    assert D.load(tmp_path / "opt.json") == adult_design == D.canonical(adult_design)


def test_corrupt_opt_json_in_out_is_refused_unless_redo(tmp_path):
    out = tmp_path / "adult"
    out.mkdir()
    (out / "opt.json").write_text('{"schema": 1, "name": ')
    r = run("parts", "--user", "adult", "--out", out)
    one_error_line(r, 2, f"design = '{out / 'opt.json'}': unusable", "give --redo to optimize again")
    assert r.seconds < 10 and tree(out) == {"opt.json": b'{"schema": 1, "name": '}
    from handcad.optimize.run import design_for_user
    assert design_for_user("adult", 0, True, out).profile.name == "adult"


def test_out_given_as_a_symlink_is_published_through_it(tmp_path):
    from handcad.export.folder import prepare_out, publish
    real = tmp_path / "real"
    real.mkdir()
    (real / "manifest.json").write_text("{}")
    link = tmp_path / "link"
    link.symlink_to(real)
    new = fileio.make_temp_dir(real)
    (new / "manifest.json").write_text('{"new": 1}')
    publish(new, prepare_out(link))
    assert link.is_symlink() and (link / "manifest.json").read_text() == '{"new": 1}'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]          # no .real.old-* left


def test_sigterm_stops_a_long_run_like_ctrl_c(tmp_path):
    out = tmp_path / "opt.json"
    p = subprocess.Popen([sys.executable, "-m", "handcad", "optimize", "--user", "adult", "-o", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and "Traceback" not in err and err.strip().splitlines()[-1] == "handcad: interrupted"
    assert list(tmp_path.iterdir()) == []


def test_interrupted_export_leaves_no_temporary_and_the_previous_set(tmp_path):
    import fixtures_check as FX
    out = tmp_path / "set"
    FX.export_fake(out, motion=False, step=False)
    before = tree(out)

    def interrupted(folder, ctx):
        raise KeyboardInterrupt                 # what Ctrl-C and SIGTERM raise (handcad.cli)
    with pytest.raises(KeyboardInterrupt):
        FX.export_fake(out, writers=[interrupted], motion=False, step=False)
    assert tree(out) == before and [p.name for p in tmp_path.iterdir()] == ["set"]


def test_progress_is_a_line_per_stage_off_a_terminal():
    import io

    from handcad.core.progress import Counter, Stages
    buf = io.StringIO()
    st = Stages("export", stream=buf)
    st("build parts")
    st("check")
    st.done()
    lines = buf.getvalue().splitlines()
    assert [line.split(": ")[1:3] for line in lines] == [["export", "build parts"], ["export", "check"]]
    c = Counter("batch", 2, stream=buf)
    c.item("anna: ok in 40 s")
    assert buf.getvalue().splitlines()[-1] == "handcad: batch 1/2: anna: ok in 40 s"
    tty = io.StringIO()
    st = Stages("export", ("a", "b"), stream=tty, terminal=True)       # a tqdm bar instead
    st("a")
    st.done()
    assert "export" in tty.getvalue() and "handcad:" not in tty.getvalue()


def test_check_help_and_batch_rows_import_no_cad(tmp_path):
    code = ("import sys\nfrom handcad.cli import main\n"
            f"main(['check', {str(tmp_path / 'none')!r}])\nmain(['profiles'])\n"
            "from handcad.batch.rows import read_rows\nimport handcad.batch.run\n"
            "bad = [m for m in ('cadquery', 'OCP') if m in sys.modules]\nassert not bad, bad\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
