"""Faults end-to-end through ``handcad.cli.main``: one line, non-zero, quick, and the hand left safe."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from clitools import default_sigint
from handcad.cli import main
from handcad.control import maestro as mp
from handcad.control.calibration_io import parse_calibration, sample_calibration
from handcad.control.emulator import PtyMaestro
from handcad.control.transport import SerialTransport

PY = sys.executable


@pytest.fixture
def calfile(tmp_path):
    p = tmp_path / "calibration.json"
    p.write_text(json.dumps(sample_calibration(speed_limit=16000, thumb_lead_s=0.05)))
    return p


def run_cli(capsys, argv):
    t0 = time.monotonic()
    code = main(argv)
    elapsed = time.monotonic() - t0
    err = capsys.readouterr().err.strip().splitlines()
    return code, err, elapsed


def grasp_argv(calfile, port, name="pinch"):
    return ["servo", "grasp", name, "--calibration", str(calfile), "--port", port, "--timeout", "0.2"]


def open_pulses_sent(emu, cal):
    """True if the last five Set Targets put every servo at its open pulse, thumb last."""
    tg = [(c[1], (c[2] | c[3] << 7) / 4) for _, c in emu.commands(mp.SET_TARGET)][-5:]
    by_ch = {s.channel: s for s in cal.servos.values()}
    return (len(tg) == 5 and all(abs(us - by_ch[ch].open_pulse_us) <= 0.25 for ch, us in tg)
            and {ch for ch, _ in tg[-2:]} == {cal.servos["thumb_flexion"].channel,
                                              cal.servos["thumb_abduction"].channel})


def assert_one_line(err, code, elapsed, *needles):
    assert code == 2
    assert len(err) == 1, err
    assert err[0].startswith("handcad: error: ")
    assert "Traceback" not in err[0]
    for n in needles:
        assert n in err[0], err[0]
    assert elapsed < 2.0


def test_silent_device(capsys, calfile):
    cal = parse_calibration(json.loads(calfile.read_text()))
    with PtyMaestro(silent=True) as dev:
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
    assert_one_line(err, code, dt, "no reply from", "Get Errors", "within 0.2 s", "safe pose 'open'")
    assert open_pulses_sent(dev.emu, cal)          # writes still work: the hand was opened


def test_garbage_replies(capsys, calfile):
    with PtyMaestro(garbage=True) as dev:
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
    assert_one_line(err, code, dt, "garbage reply", "Get Errors", "safe pose")


def test_stale_bytes_from_before_open_are_discarded(capsys, calfile):
    with PtyMaestro() as dev:
        os.write(dev.master, b"\x55\x66")          # left over from an earlier session
        time.sleep(0.05)
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
    # the port is flushed on open, so stale bytes are discarded and the grasp works
    assert code == 0, err


def test_error_bits_named(capsys, calfile):
    cal = parse_calibration(json.loads(calfile.read_text()))
    with PtyMaestro(errors=0x0011) as dev:
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
    assert_one_line(err, code, dt, "reports errors 0x0011", "serial signal error", "serial protocol error",
                    "hand sent to safe pose 'open'")
    assert open_pulses_sent(dev.emu, cal)
    assert not [c for _, c in dev.emu.commands(mp.SET_TARGET)
                if cal.servos["thumb_flexion"].channel == c[1]
                and abs((c[2] | c[3] << 7) / 4 - cal.servos["thumb_flexion"].closed_pulse_us) < 1]


def test_error_bits_after_the_grasp(capsys, calfile):
    with PtyMaestro() as dev:
        orig = dev.emu._execute

        def execute(cmd):
            out = orig(cmd)
            if cmd[0] == mp.SET_TARGET and len(dev.emu.commands(mp.SET_TARGET)) == 3:
                dev.emu.errors |= 0x0020          # serial timeout error during the grasp
            return out
        dev.emu._execute = execute
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
    assert_one_line(err, code, dt, "serial timeout error", "safe pose")


def test_port_closed_mid_grasp(capsys, calfile):
    # 1 Get Errors + 10 limit commands + 2 thumb targets, then the link dies before the fingers
    with PtyMaestro(hangup_after=13) as dev:
        code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
        log = dev.emu.commands()
    assert_one_line(err, code, dt, "lost the connection to", "Set Target", "unplugged?",
                    "switch the servo power off")
    assert len(log) == 13


def test_missing_port(capsys, calfile):
    code, err, dt = run_cli(capsys, grasp_argv(calfile, "/dev/ttyHANDCAD-missing"))
    assert_one_line(err, code, dt, "not found", "handcad servo ports")


def test_busy_port(capsys, calfile):
    with PtyMaestro() as dev:
        holder = SerialTransport(dev.port)
        try:
            code, err, dt = run_cli(capsys, grasp_argv(calfile, dev.port))
        finally:
            holder.close()
        assert dev.emu.log == []                  # nothing was sent
    assert_one_line(err, code, dt, "is busy")


def test_bad_calibration_refused_before_the_port_is_opened(capsys, tmp_path):
    data = sample_calibration()
    data["servos"]["index"]["closed"]["pulse_us"] = 2500.0      # beyond the MG90S's 2400 us
    p = tmp_path / "calibration.json"
    p.write_text(json.dumps(data))
    with PtyMaestro() as dev:
        code, err, dt = run_cli(capsys, grasp_argv(p, dev.port))
        assert dev.emu.log == []
    assert_one_line(err, code, dt, "servos.index.closed.pulse_us = 2500.0", "[500, 2400]")


def test_subprocess_missing_port_no_traceback(calfile):
    t0 = time.monotonic()
    r = subprocess.run([PY, "-m", "handcad", "servo", "home", "--calibration", str(calfile),
                        "--port", "/dev/ttyHANDCAD-missing"], capture_output=True, text=True, timeout=20)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and "not found" in r.stderr and "Traceback" not in r.stderr
    assert time.monotonic() - t0 < 5.0            # includes interpreter start-up


def test_subprocess_ctrl_c_sends_safe_pose(calfile):
    p = subprocess.Popen([PY, "-m", "handcad", "servo", "toggle", "--calibration", str(calfile), "--simulate",
                          "--trace"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, preexec_fn=default_sigint)
    try:
        p.stdin.write("\n")                       # close the hand
        p.stdin.flush()
        deadline = time.monotonic() + 10
        line = ""
        while "closed" not in line and time.monotonic() < deadline:
            line = p.stdout.readline()
        assert "closed: medium_wrap" in line
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=5)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130
    assert err.strip().splitlines() == ["handcad: interrupted: hand sent to safe pose 'open'"]
    assert "Traceback" not in err
    # the trace ends with the opening: 3 finger targets then 2 thumb targets
    tail = [ln for ln in out.splitlines() if "Set Target" in ln][-5:]
    assert [ln.split(" ch")[1].split()[0] for ln in tail] == ["0", "1", "2", "3", "4"]
