"""A minimal second controller: an ASCII line protocol in the style of Open Bionics Beetroot.

Beetroot firmware (115200 baud, lines ended by CR or LF) reads ``F<n> P<0-100>``
(finger n to a position percentage) and ``F<n> S<0-255>`` (finger speed);
``G<n>`` selects a built-in grip (it bypasses the range guard; handcad never
calls :meth:`BeetrootDriver.grip`). Here a channel is a finger number and the
percentage is the position inside the channel's calibrated range (its lower
pulse = 0), so the same guard (range, limits before the first move) applies.
This controller has no error register or motion query; acceleration is ignored;
it cannot make a servo limp (``off`` raises: ``P0`` would close a reversed finger).
"""
from __future__ import annotations

from handcad.control.driver import ServoDriver, ServoError


class BeetrootDriver(ServoDriver):
    name = "Beetroot ASCII hand"
    resolution_us = 0.25

    def __init__(self, transport):
        super().__init__()
        self.t, self.port = transport, transport.port

    def _line(self, text: str, what: str) -> None:
        self.t.write((text + "\r\n").encode("ascii"), what)

    def _send_target(self, channel: int, units: int) -> None:
        lim = self.limits(channel)
        span = lim.hi_us - lim.lo_us
        pct = 0 if span <= 0 else round(100 * (units * self.resolution_us - lim.lo_us) / span)
        self._line(f"F{channel} P{min(max(pct, 0), 100)}", f"sending a position to finger {channel}")

    def _send_speed(self, channel: int, speed: int) -> None:
        self._line(f"F{channel} S{min(max(speed, 0), 255)}", f"sending a speed to finger {channel}")

    def _send_accel(self, channel: int, accel: int) -> None:
        pass

    def _send_off(self, channel: int) -> None:
        # "P0" is not limp: it drives the finger to the low end of its range, the closed end of a reversed
        # servo. The protocol has no command that stops the pulses.
        raise ServoError(f"{self.name} has no command that stops the servo pulses (finger {channel}): "
                         "switch the servo power off")

    def grip(self, number: int) -> None:
        self._line(f"G{int(number)}", "selecting a grip")

    def check_errors(self) -> None:
        pass

    def is_moving(self) -> bool:
        return False

    def close(self) -> None:
        self.t.close()
