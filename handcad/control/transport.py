"""Byte transports: a serial port (pyserial) or an in-process loopback to an emulator.

Every operating-system fault becomes a one-line :class:`ServoError` naming the
port and what was being done; nothing here knows about servos.
"""
from __future__ import annotations

import errno
from typing import Protocol

from handcad.control.driver import ServoError


class Transport(Protocol):
    port: str

    def write(self, data: bytes, what: str) -> None: ...
    def read(self, n: int, what: str) -> bytes: ...
    def pending(self) -> int: ...
    def close(self) -> None: ...


def open_failure(err: Exception) -> str | None:
    """Why a serial port did not open: "missing", "busy", "permission", or None (something else). From the
    error number when pyserial gives one, else from its message."""
    code = getattr(err, "errno", None)
    text = str(err)
    low = text.lower()
    if code == errno.ENOENT or "no such file" in low or ("could not open port" in low and "2]" in text):
        return "missing"
    if code in (errno.EBUSY, errno.EAGAIN, errno.EWOULDBLOCK) or "exclusively lock" in low or "busy" in low \
            or "errno 16" in low:
        return "busy"
    if code in (errno.EACCES, errno.EPERM) or "ermission" in text or "errno 13" in low:
        return "permission"
    return None


def first_line(err: Exception) -> str:
    text = str(err)
    return text.splitlines()[0] if text else type(err).__name__


def _open_error(port: str, err: Exception) -> ServoError:
    why = open_failure(err)
    if why == "missing":
        return ServoError(f"serial port {port} not found: is the controller plugged in? "
                          "('handcad servo ports' lists the ports)")
    if why == "busy":
        return ServoError(f"serial port {port} is busy: another program (Maestro Control Center, "
                          "a second handcad) has it open")
    if why == "permission":
        return ServoError(f"no permission to open serial port {port}: add yourself to the 'dialout' group")
    return ServoError(f"cannot open serial port {port}: {first_line(err)}")


class SerialTransport:
    """A pyserial port, opened exclusively. ``timeout`` bounds every reply."""

    def __init__(self, port: str, baudrate: int = 9600, timeout: float = 0.25, write_timeout: float = 0.5):
        import serial  # pyserial; imported here so the CLI starts fast

        self.port, self.timeout = port, timeout
        self._serial_mod = serial
        faults = [serial.SerialException, OSError, TypeError, AttributeError, ValueError]
        try:
            import termios  # tcdrain on a vanished tty raises termios.error, not OSError
            faults.append(termios.error)
        except ImportError:
            pass
        self._faults = tuple(faults)
        try:
            self._ser = serial.Serial(port, baudrate=baudrate, timeout=timeout,
                                      write_timeout=write_timeout, exclusive=True)
        except self._faults as err:
            raise _open_error(port, err) from None
        try:
            self._ser.reset_input_buffer()
        except self._faults as err:
            self.close()
            raise _open_error(port, err) from None

    def _lost(self, what: str, err: Exception) -> ServoError:
        text = str(err).splitlines()[0] if str(err) else type(err).__name__
        return ServoError(f"lost the connection to {self.port} while {what} ({text}): unplugged?")

    def write(self, data: bytes, what: str) -> None:
        try:
            n = self._ser.write(data)
            self._ser.flush()
        except self._serial_mod.SerialTimeoutException:
            raise ServoError(f"{self.port} did not accept data within {self._ser.write_timeout} s "
                             f"while {what}") from None
        except self._faults as err:
            raise self._lost(what, err) from None
        if n is not None and n != len(data):
            raise ServoError(f"{self.port}: wrote {n} of {len(data)} bytes while {what}")

    def read(self, n: int, what: str) -> bytes:
        try:
            return bytes(self._ser.read(n))
        except self._faults as err:
            raise self._lost(what, err) from None

    def pending(self) -> int:
        try:
            return int(self._ser.in_waiting)
        except self._faults as err:
            raise self._lost("checking for input", err) from None


    def close(self) -> None:
        try:
            self._ser.close()
        except Exception:  # closing a dead port must not hide the original fault
            pass


class LoopbackTransport:
    """Feeds written bytes straight to an emulator object (``feed(bytes) -> bytes``); no OS, no threads."""

    def __init__(self, device, port: str = "simulated-maestro"):
        self.device, self.port = device, port
        self._rx = bytearray()
        self.closed = False

    def write(self, data: bytes, what: str) -> None:
        if self.closed or getattr(self.device, "hung_up", False):
            raise ServoError(f"lost the connection to {self.port} while {what} (closed): unplugged?")
        self._rx += self.device.feed(bytes(data))

    def read(self, n: int, what: str) -> bytes:
        out, self._rx = bytes(self._rx[:n]), self._rx[n:]
        return out

    def pending(self) -> int:
        return len(self._rx)

    def close(self) -> None:
        self.closed = True
