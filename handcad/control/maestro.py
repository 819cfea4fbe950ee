"""Pololu Maestro compact serial protocol: byte encoding (pure functions) and the driver.

Compact protocol (Maestro user's guide, "Serial Servo Commands"): a command byte
with the top bit set, then 7-bit data bytes. 14-bit values go low 7 bits first,
then the high 7 bits. Targets are in quarter-microseconds; 0 stops the pulses.

    Set Target        0x84, ch, lo, hi
    Set Speed         0x87, ch, lo, hi     (0.25 µs / 10 ms units, 0 = unlimited)
    Set Acceleration  0x89, ch, lo, hi     (0.25 µs / 10 ms / 80 ms units, 0 = unlimited)
    Get Position      0x90, ch         ->  2 bytes, little endian, quarter-µs
    Get Moving State  0x93             ->  1 byte, 0 or 1
    Get Errors        0xA1             ->  2 bytes, little endian; reading clears them
    Go Home           0xA2
"""
from __future__ import annotations

from handcad.control.driver import ControllerFault, ServoDriver, ServoError

SET_TARGET, SET_SPEED, SET_ACCEL = 0x84, 0x87, 0x89
GET_POSITION, GET_MOVING, GET_ERRORS, GO_HOME = 0x90, 0x93, 0xA1, 0xA2

# Maestro error register, bit -> name (user's guide section 4.b "Errors").
ERROR_BITS = {
    0: "serial signal error",
    1: "serial overrun error",
    2: "serial RX buffer full",
    3: "serial CRC error",
    4: "serial protocol error",
    5: "serial timeout error",
    6: "script stack error",
    7: "script call stack error",
    8: "script program counter error",
}
ERROR_MASK = (1 << 9) - 1
MAX_VALUE = (1 << 14) - 1


def _u14(value: int, what: str) -> tuple[int, int]:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_VALUE:
        raise ValueError(f"{what} {value!r} not an integer in 0..{MAX_VALUE}")
    return value & 0x7F, (value >> 7) & 0x7F


def _ch(channel: int) -> int:
    if isinstance(channel, bool) or not isinstance(channel, int) or not 0 <= channel <= 23:
        raise ValueError(f"channel {channel!r} not in 0..23")
    return channel


def set_target(channel: int, quarter_us: int) -> bytes:
    return bytes((SET_TARGET, _ch(channel), *_u14(quarter_us, "target")))


def set_speed(channel: int, speed: int) -> bytes:
    return bytes((SET_SPEED, _ch(channel), *_u14(speed, "speed")))


def set_acceleration(channel: int, accel: int) -> bytes:
    if not 0 <= accel <= 255:
        raise ValueError(f"acceleration {accel!r} not in 0..255")
    return bytes((SET_ACCEL, _ch(channel), *_u14(accel, "acceleration")))


def get_position(channel: int) -> bytes:
    return bytes((GET_POSITION, _ch(channel)))


def get_moving_state() -> bytes:
    return bytes((GET_MOVING,))


def get_errors() -> bytes:
    return bytes((GET_ERRORS,))


def go_home() -> bytes:
    return bytes((GO_HOME,))


def decode_u16(reply: bytes) -> int:
    return reply[0] | (reply[1] << 8)


def error_names(bits: int) -> tuple[str, ...]:
    """Names of the set bits; unknown bits are named by number."""
    names = [ERROR_BITS.get(i, f"bit {i}") for i in range(16) if bits & (1 << i)]
    return tuple(names)


def describe_errors(bits: int) -> str:
    return f"0x{bits:04X} (" + ", ".join(error_names(bits)) + ")"


class MaestroDriver(ServoDriver):
    """A Maestro on a :class:`~handcad.control.transport.Transport`.

    Every query reads exactly its reply length within the transport timeout;
    a short reply is "no reply", an impossible value or trailing bytes are
    "garbage". Both raise :class:`ServoError`.
    """

    name = "Pololu Maestro"
    resolution_us = 0.25

    def __init__(self, transport, channels: int = 6):
        super().__init__()
        self.t, self.channels = transport, channels
        self.port = transport.port

    # -- transmit ------------------------------------------------------------
    def _send(self, data: bytes, what: str) -> None:
        self.t.write(data, what)

    def _channel(self, channel: int) -> int:
        if not 0 <= channel < self.channels:
            raise ServoError(f"channel {channel} not on a {self.channels}-channel Maestro")
        return channel

    def _send_target(self, channel: int, units: int) -> None:
        self._send(set_target(self._channel(channel), units), f"sending Set Target to channel {channel}")

    def _send_speed(self, channel: int, speed: int) -> None:
        self._send(set_speed(self._channel(channel), speed), f"sending Set Speed to channel {channel}")

    def _send_accel(self, channel: int, accel: int) -> None:
        self._send(set_acceleration(self._channel(channel), accel),
                   f"sending Set Acceleration to channel {channel}")

    def _send_off(self, channel: int) -> None:
        self._send(set_target(self._channel(channel), 0), f"turning channel {channel} off")

    def go_home(self) -> None:
        self._send(go_home(), "sending Go Home")

    # -- queries -------------------------------------------------------------
    def _query(self, cmd: bytes, n: int, what: str) -> bytes:
        if self.t.pending():
            junk = self.t.read(self.t.pending(), what)
            raise ServoError(f"garbage from {self.port} before {what}: {junk[:8].hex(' ')}"
                             f"{' ...' if len(junk) > 8 else ''} (wrong device or baud rate?)")
        self.t.write(cmd, f"sending {what}")
        reply = self.t.read(n, f"waiting for the reply to {what}")
        if len(reply) < n:
            timeout = getattr(self.t, "timeout", None)
            within = f" within {timeout} s" if timeout else ""
            got = f" (got {len(reply)} of {n} bytes)" if reply else ""
            raise ServoError(f"no reply from {self.port} to {what}{within}{got}: is it a Maestro in "
                             "USB Dual Port mode, and powered?")
        if self.t.pending():
            extra = self.t.read(self.t.pending(), what)
            raise ServoError(f"garbage reply from {self.port} to {what}: {(reply + extra)[:8].hex(' ')} "
                             f"({len(reply) + len(extra)} bytes, expected {n})")
        return reply

    def get_errors(self) -> int:
        reply = self._query(get_errors(), 2, "Get Errors")
        bits = decode_u16(reply)
        if bits & ~ERROR_MASK:
            raise ServoError(f"garbage reply from {self.port} to Get Errors: {reply.hex(' ')} "
                             "(bits a Maestro never sets)")
        return bits

    def check_errors(self) -> None:
        bits = self.get_errors()
        if bits:
            raise ControllerFault(f"Maestro on {self.port} reports errors {describe_errors(bits)}",
                                  bits, error_names(bits))

    def get_position(self, channel: int) -> float:
        reply = self._query(get_position(self._channel(channel)), 2, f"Get Position of channel {channel}")
        value = decode_u16(reply)
        if value > MAX_VALUE:
            raise ServoError(f"garbage reply from {self.port} to Get Position: {reply.hex(' ')}")
        return value * self.resolution_us

    def is_moving(self) -> bool:
        reply = self._query(get_moving_state(), 1, "Get Moving State")
        if reply[0] not in (0, 1):
            raise ServoError(f"garbage reply from {self.port} to Get Moving State: {reply.hex(' ')}")
        return bool(reply[0])

    def close(self) -> None:
        self.t.close()
