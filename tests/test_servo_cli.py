"""``handcad servo ...`` with --simulate and over a pty: grasp, home, toggle, calibrate, off, ports."""
from __future__ import annotations

import io
import json
import sys
from types import SimpleNamespace

import pytest

from handcad.cli import main
from handcad.control import maestro as mp
from handcad.control import servo_cli
from handcad.control.calibration_io import load_calibration, sample_calibration
from handcad.control.emulator import MaestroEmulator, PtyMaestro


@pytest.fixture
def calfile(tmp_path):
    p = tmp_path / "calibration.json"
    p.write_text(json.dumps(sample_calibration(speed_limit=16000, thumb_lead_s=0.02)))
    return p


def args(cmd, calfile, **kw):
    base = dict(calibration=str(calfile), port=None, simulate=True, timeout=0.25, trace=False,
                settle_timeout=2.0, servo_command=cmd)
    base.update(kw)
    return SimpleNamespace(**base)


def set_targets(emu):
    return [(c[1], (c[2] | c[3] << 7) / 4) for _, c in emu.commands(mp.SET_TARGET)]


def test_simulate_grasp_and_home(calfile, capsys):
    assert main(["servo", "grasp", "pinch", "--calibration", str(calfile), "--simulate"]) == 0
    assert capsys.readouterr().out.strip() == "grasp pinch: done"
    assert main(["servo", "home", "--calibration", str(calfile), "--simulate", "--trace"]) == 0
    out = capsys.readouterr().out
    assert "home (open): done" in out and "84 00" in out and "Set Speed ch4 16000" in out


def test_simulate_with_the_default_sample_speeds(tmp_path, capsys):
    # the file as the generator will write it: speed 40, accel 10, 0.5 s thumb lead.
    # A Maestro channel that was off jumps to its first target, so the first grasp settles at once.
    p = tmp_path / "calibration.json"
    p.write_text(json.dumps(sample_calibration()))
    assert main(["servo", "grasp", "pinch", "--calibration", str(p), "--simulate"]) == 0
    assert capsys.readouterr().out.strip() == "grasp pinch: done"


def test_slow_servos_report_motion_then_settle(tmp_path):
    from handcad.control.calibration_io import parse_calibration
    from handcad.control.grasp import GraspController, open_driver

    cal = parse_calibration(sample_calibration(speed_limit=400, thumb_lead_s=0.0))   # 400 x 0.25 us / 10 ms = 10 us/ms
    with GraspController(open_driver(cal, simulate=True), cal) as hand:
        hand.open()
        # index travels 1615 us at most at 10 us/ms, ramping at accel 10 (10 x 0.25 us / 10 ms / 80 ms =
        # 3125 us/s^2): it never reaches full speed, a 2 sqrt(1615 / 3125) = 1.44 s triangle, as on the device
        hand.grasp("small_diameter")
        assert hand.driver.is_moving()
        assert not hand.wait_until_still(0.5)
        assert hand.wait_until_still(3.0)


def test_unknown_preset_is_a_one_line_error(calfile, capsys):
    assert main(["servo", "grasp", "fist", "--calibration", str(calfile), "--simulate"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["handcad: error: grasp = 'fist': a preset of the calibration file: open, rest, medium_wrap, "
                   "large_diameter, small_diameter, pinch, lateral, writing_tripod"]


def test_clamp_warning_printed(tmp_path, capsys):
    data = sample_calibration(speed_limit=16000, thumb_lead_s=0.0)
    data["presets"]["pinch"]["index"] = 1.5
    p = tmp_path / "c.json"
    p.write_text(json.dumps(data))
    assert main(["servo", "grasp", "pinch", "--calibration", str(p), "--simulate"]) == 0
    assert "warning: presets.pinch.index = 1.5 is outside [0, 1]; clamped to 1" in capsys.readouterr().err


def test_port_and_simulate_exclusive(calfile):
    with pytest.raises(SystemExit) as ei:
        main(["servo", "grasp", "pinch", "--calibration", str(calfile), "--simulate", "--port", "/dev/x"])
    assert ei.value.code == 2


def test_grasp_over_pty(calfile, capsys):
    cal = load_calibration(calfile)
    with PtyMaestro() as dev:
        assert main(["servo", "grasp", "lateral", "--calibration", str(calfile), "--port", dev.port]) == 0
    tg = set_targets(dev.emu)
    assert len(tg) == 5
    for (ch, us) in tg:
        (s,) = [s for s in cal.servos.values() if s.channel == ch]
        assert abs(us - s.pulse(cal.presets["lateral"][s.name])) <= 0.25


def test_toggle_paper_experiment(calfile):
    cal = load_calibration(calfile)
    emu = MaestroEmulator()
    out = io.StringIO()
    code = servo_cli.cmd_toggle(args("toggle", calfile, grasp="medium_wrap"), emulator=emu,
                                inp=io.StringIO("\n\n\nq\n"), out=out)
    assert code == 0
    text = out.getvalue()
    assert text.count("closed: medium_wrap") == 2 and text.rstrip().endswith("hand open; done")
    tg = set_targets(emu)
    # initial open, close, open, close, final open: 5 moves x 5 servos
    assert len(tg) == 25
    thumbs = {cal.servos["thumb_flexion"].channel, cal.servos["thumb_abduction"].channel}
    close1 = tg[5:10]
    assert {ch for ch, _ in close1[:2]} == thumbs                  # closing: thumb first
    open1 = tg[10:15]
    assert {ch for ch, _ in open1[3:]} == thumbs                   # opening: thumb last
    assert all(abs(us - cal.servos[n].open_pulse_us) <= 0.25
               for (ch, us) in tg[-5:] for n in cal.servos if cal.servos[n].channel == ch)


def test_toggle_end_of_input_leaves_hand_open(calfile, monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n"))        # close once, then EOF
    assert main(["servo", "toggle", "--calibration", str(calfile), "--simulate"]) == 0
    assert "hand open; done" in capsys.readouterr().out


def test_calibrate_records_and_writes_back(calfile, capsys):
    before = load_calibration(calfile)
    emu = MaestroEmulator()
    script = "\n".join(["+++", "-", "=3000", "=650", "o", "=2100", "c", "n",    # index
                        "n", "n", "n", "n", "y"]) + "\n"                        # others unchanged
    out = io.StringIO()
    code = servo_cli.cmd_calibrate(args("calibrate", calfile, step=10.0, servo=None), emulator=emu,
                                   inp=io.StringIO(script), out=out)
    assert code == 0, out.getvalue()
    text = out.getvalue()
    assert "stopped at 2400.00 us" in text
    assert "index: open 650.00 us, closed 2100.00 us" in text and "WARNING: the design needs 24 mm" in text
    after = load_calibration(calfile)
    assert (after.servos["index"].open_pulse_us, after.servos["index"].closed_pulse_us) == (650.0, 2100.0)
    assert after.servos["middle"] == before.servos["middle"]
    (h,) = after.history
    assert set(h["servos"]) == {"index"} and h["servos"]["index"]["open"]["pulse_us"] == 605.6
    # jogging went to 605.6+30-10 and was stopped at the catalogue limit, never beyond
    idx = [us for ch, us in set_targets(emu) if ch == 0]
    assert pytest.approx(625.5, abs=0.25) in idx and max(idx) == 2400.0 and min(idx) >= 500.0
    assert abs(idx[-1] - 650.0) <= 0.25                       # finished at the new open pulse


def test_calibrate_quit_saves_nothing(calfile):
    text = calfile.read_text()
    code = servo_cli.cmd_calibrate(args("calibrate", calfile, step=10.0, servo=["thumb_flexion"]),
                                   emulator=MaestroEmulator(), inp=io.StringIO("+\nc\nq\n"), out=io.StringIO())
    assert code == 1 and calfile.read_text() == text


def test_off(calfile, capsys):
    emu = MaestroEmulator()
    assert servo_cli.cmd_off(args("off", calfile), emulator=emu) == 0
    assert set_targets(emu) == [(ch, 0.0) for ch in range(5)]


def test_ports_lists_and_marks_maestro(monkeypatch, capsys):
    from serial.tools import list_ports

    fake = [SimpleNamespace(device="/dev/ttyACM1", description="Pololu Micro Maestro 6", hwid="USB VID:PID=1FFB:0089",
                            vid=0x1FFB, location="1-1:1.2", interface=None),
            SimpleNamespace(device="/dev/ttyACM0", description="Pololu Micro Maestro 6", hwid="USB VID:PID=1FFB:0089",
                            vid=0x1FFB, location="1-1:1.0", interface=None)]
    monkeypatch.setattr(list_ports, "comports", lambda: fake)
    assert main(["servo", "ports"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("/dev/ttyACM0") and lines[0].endswith("<- Maestro command port")
    assert lines[1].endswith("(Maestro TTL port)")
    monkeypatch.setattr(list_ports, "comports", lambda: [])
    assert main(["servo", "ports"]) == 0
    assert capsys.readouterr().out.strip() == "no serial ports found"


def test_unexpected_error_is_one_line_and_safe(calfile, capsys, monkeypatch):
    from handcad.control.grasp import GraspController

    def boom(self, name):
        raise RuntimeError("bug in a preset")
    monkeypatch.setattr(GraspController, "grasp", boom)
    assert main(["servo", "grasp", "pinch", "--calibration", str(calfile), "--simulate"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["handcad: error: unexpected RuntimeError: bug in a preset; hand sent to safe pose 'open' "
                   "(please report this)"]
