"""Maestro compact protocol: exact bytes on a real pseudo-terminal through pyserial."""
from __future__ import annotations

import time

import pytest

from handcad.control import maestro as mp
from handcad.control.beetroot import BeetrootDriver
from handcad.control.driver import ControllerFault, ServoError
from handcad.control.emulator import MaestroEmulator, PtyMaestro
from handcad.control.maestro import MaestroDriver
from handcad.control.transport import LoopbackTransport, SerialTransport


def wait_for(pred, timeout=1.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.005)
    return pred()


@pytest.fixture
def pty():
    with PtyMaestro() as dev:
        yield dev


@pytest.fixture
def driver(pty):
    d = MaestroDriver(SerialTransport(pty.port, timeout=0.3), channels=6)
    yield d
    d.close()


def test_encoders_pure():
    assert mp.set_target(0, 6000) == bytes.fromhex("84 00 70 2E")
    assert mp.set_target(5, 0) == bytes.fromhex("84 05 00 00")
    assert mp.set_target(1, 16383) == bytes.fromhex("84 01 7F 7F")
    assert mp.set_speed(2, 40) == bytes.fromhex("87 02 28 00")
    assert mp.set_acceleration(3, 10) == bytes.fromhex("89 03 0A 00")
    assert mp.get_position(4) == bytes.fromhex("90 04")
    assert mp.get_moving_state() == b"\x93"
    assert mp.get_errors() == b"\xA1"
    assert mp.go_home() == b"\xA2"
    for bad in (-1, 16384, 1.5, True):
        with pytest.raises(ValueError):
            mp.set_target(0, bad)
    with pytest.raises(ValueError):
        mp.set_acceleration(0, 256)
    assert mp.error_names(0x0011) == ("serial signal error", "serial protocol error")
    assert "script program counter error" in mp.describe_errors(0x100)


def test_exact_bytes_on_the_wire(pty, driver):
    driver.configure(0, 500.0, 2500.0, speed=40, accel=10)
    driver.set_target(0, 1500.0)
    driver.go_home()
    driver.off(0)
    assert wait_for(lambda: len(pty.emu.log) == 5)
    assert [c for _, c in pty.emu.log] == [bytes.fromhex("87 00 28 00"), bytes.fromhex("89 00 0A 00"),
                                           bytes.fromhex("84 00 70 2E"), b"\xA2", bytes.fromhex("84 00 00 00")]


def test_queries_parse_replies(pty, driver):
    assert driver.get_errors() == 0
    driver.configure(2, 1000.0, 2000.0, speed=1, accel=1)
    driver.set_target(2, 1234.5)          # 4938 quarter-us
    assert driver.get_position(2) == pytest.approx(1234.5)   # first target after 'off' is immediate
    assert driver.is_moving() is False
    driver.set_target(2, 1800.0)          # speed 1: 0.25 us / 10 ms -> moving for seconds
    assert driver.is_moving() is True
    assert 1234.5 <= driver.get_position(2) < 1300
    sent = [c for _, c in pty.emu.log]
    assert bytes.fromhex("90 02") in sent and b"\x93" in sent and b"\xA1" in sent


def test_error_bits_are_named(pty, driver):
    pty.emu.errors = 0x0012
    with pytest.raises(ControllerFault) as ei:
        driver.check_errors()
    assert ei.value.bits == 0x12
    assert "serial overrun error" in str(ei.value) and "serial protocol error" in str(ei.value)
    driver.check_errors()               # reading cleared them


def test_emulator_flags_protocol_errors():
    emu = MaestroEmulator()
    assert emu.feed(bytes.fromhex("84 00 70")) == b""
    emu.feed(bytes.fromhex("84 00 70 2E"))      # command byte mid-command
    assert emu.feed(b"\xA1") == bytes((0x10, 0))
    emu.feed(b"\x05")                            # data byte without a command
    assert emu.feed(b"\xA1") == bytes((0x10, 0))
    assert emu.feed(b"\xA1") == b"\x00\x00"


def test_guard_refuses_unconfigured_and_out_of_range():
    emu = MaestroEmulator()
    d = MaestroDriver(LoopbackTransport(emu))
    with pytest.raises(ServoError, match="before its range"):
        d.set_target(0, 1500.0)
    d.configure(0, 605.6, 2220.0, 40, 10)
    with pytest.raises(ServoError, match="outside the calibrated range"):
        d.set_target(0, 2300.0)
    with pytest.raises(ServoError, match="not a number"):
        d.set_target(0, float("nan"))
    # rounding goes inward: 605.6 us -> 2423 quarter-us (605.75), never 2422 (605.5)
    assert d.set_target(0, 605.6) == 2423
    assert d.set_target(0, 2220.0) == 8880
    targets = [c for _, c in emu.log if c[0] == mp.SET_TARGET]
    assert all(605.6 <= (c[2] | c[3] << 7) / 4 <= 2220.0 for c in targets)


class _Sink:
    """A transport that keeps what is written."""
    port = "sink"

    def __init__(self):
        self.data = b""

    def write(self, data, what):
        self.data += data

    def close(self):
        pass


def test_beetroot_ascii_driver():
    t = _Sink()
    d = BeetrootDriver(t)
    d.configure(1, 1000.0, 2000.0, speed=120, accel=5)
    d.set_target(1, 1750.0)
    d.grip(3)
    assert t.data == b"F1 S120\r\nF1 P75\r\nG3\r\n"
    with pytest.raises(ServoError, match="no command that stops"):     # P0 is a position, not limp
        d.off(1)
    assert t.data.endswith(b"G3\r\n")
    with pytest.raises(ServoError):
        d.set_target(1, 2100.0)


def test_range_narrower_than_one_step_is_refused_before_anything_is_sent():
    t = _Sink()
    d = BeetrootDriver(t)
    with pytest.raises(ServoError, match="narrower than one step"):
        d.configure(1, 1000.05, 1000.2, speed=10, accel=5)     # no quarter-microsecond inside
    assert t.data == b"" and d.limits(1) is None
    with pytest.raises(ServoError, match="before its range"):
        d.set_target(1, 1000.1)


def test_serial_open_failures_are_classified_for_servo_and_emg_ports():
    import errno

    from handcad.control.emg.sources import _serial_open_error
    from handcad.control.transport import _open_error, open_failure

    class SerialException(OSError):
        pass

    cases = [(SerialException(errno.ENOENT, "could not open port /dev/x: [Errno 2] No such file"), "missing", "not found"),
             (SerialException(errno.EBUSY, "could not exclusively lock port /dev/x"), "busy", "is busy"),
             (SerialException(errno.EACCES, "could not open port /dev/x: [Errno 13] Permission denied"), "permission",
              "no permission"),
             (OSError("could not open port /dev/x: [Errno 16] Device or resource busy"), "busy", "is busy"),
             (OSError("something else"), None, "cannot open")]
    for err, why, words in cases:
        assert open_failure(err) == why, err
        assert words in str(_open_error("/dev/x", err)) and words in str(_serial_open_error("/dev/x", err))


def test_the_emulator_ramps_at_the_acceleration_limit():
    """A move of 1000 us at speed 40 (1000 us/s) and accel 10 (3125 us/s^2): full speed needs 320 us of ramp
    (160 us) each way, so a trapezoid of 0.32 s up, 0.68 s at speed and 0.32 s down (1.32 s); a quarter of the
    way through its ramp it has covered 1/16 of the ramp's 160 us."""
    from handcad.control.emulator import MaestroEmulator
    now = [0.0]
    emu = MaestroEmulator(clock=lambda: now[0])
    emu.feed(mp.set_target(0, 6000))                   # 1500 us; off -> jumps to its first target
    emu.feed(mp.set_speed(0, 40) + mp.set_acceleration(0, 10))
    emu.feed(mp.set_target(0, 10000))
    at = lambda t: (now.__setitem__(0, t), emu.position(0) / 4.0)[1]
    assert at(0.0) == 1500.0
    assert at(0.08) == pytest.approx(1500.0 + 0.5 * 3125 * 0.08 ** 2, abs=0.5)
    assert at(0.66) == pytest.approx(2000.0, abs=0.5)
    assert at(1.31) < 2500.0 and at(1.33) == 2500.0 and not emu.moving(1.33)
