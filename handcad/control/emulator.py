"""A Micro Maestro emulator: the compact byte protocol, timed motion, and injectable faults.

:class:`MaestroEmulator` is the device: ``feed(bytes) -> reply bytes``, with a log
of every complete command and the time it was received. It backs ``--simulate``
through :class:`~handcad.control.transport.LoopbackTransport`, and
:class:`PtyMaestro` serves it on a pseudo-terminal so the real pyserial path
can be exercised without hardware.

Motion: a target moves the channel's position at most at its speed limit (0.25 µs per
10 ms per unit), ramping up and down at its acceleration limit (speed units per 80 ms),
as :mod:`handcad.control.motion` (which the simulation replays) has it; 0 = no limit,
both 0 = instantly. A move starts from rest (the device keeps its speed when a moving
channel is retargeted). A channel that was off jumps straight to its first target,
as on the device.

Faults: ``silent`` (never answers), ``garbage`` (answers queries with junk),
``errors`` (error bits reported by the next Get Errors), ``hangup_after``
(the link dies after that many commands: the pty master is closed).
"""
from __future__ import annotations

import os
import select
import threading
import time
import tty

from handcad.control import maestro as mp
from handcad.control import motion

_DATA_LEN = {mp.SET_TARGET: 3, mp.SET_SPEED: 3, mp.SET_ACCEL: 3, mp.GET_POSITION: 1,
             mp.GET_MOVING: 0, mp.GET_ERRORS: 0, mp.GO_HOME: 0}
PROTOCOL_ERROR = 1 << 4


class MaestroEmulator:
    def __init__(self, channels: int = 6, *, clock=time.monotonic, errors: int = 0, silent: bool = False,
                 garbage: bool = False, hangup_after: int | None = None):
        self.channels, self.clock = channels, clock
        self.errors, self.silent, self.garbage, self.hangup_after = errors, silent, garbage, hangup_after
        self.log: list[tuple[float, bytes]] = []
        self.targets = [0] * channels
        self.speeds = [0] * channels
        self.accels = [0] * channels
        self._from = [0.0] * channels      # position when the current move began, quarter-µs
        self._t0 = [0.0] * channels
        self._cmd = bytearray()
        self.hung_up = False
        self._lock = threading.RLock()

    # -- motion ----------------------------------------------------------------
    def position(self, ch: int, now: float | None = None) -> int:
        now = self.clock() if now is None else now
        target, start, speed, accel = self.targets[ch], self._from[ch], self.speeds[ch], self.accels[ch]
        if target == 0 or start == 0 or (speed == 0 and accel == 0):
            return target
        d = abs(target - start)                                        # quarter-us
        v = speed / motion.SPEED_PERIOD_S if speed else None          # quarter-us per s
        a = accel / motion.SPEED_PERIOD_S / motion.ACCEL_PERIOD_S if accel else None
        step = d * motion.fraction_done(d, v, a, now - self._t0[ch])
        if d - step < 0.5:
            return target
        return int(start + step if target > start else start - step)

    def moving(self, now: float | None = None) -> bool:
        now = self.clock() if now is None else now
        return any(self.position(ch, now) != self.targets[ch] for ch in range(self.channels))

    # -- protocol --------------------------------------------------------------
    def feed(self, data: bytes) -> bytes:
        out = bytearray()
        with self._lock:
            for b in data:
                if self.hung_up:
                    break
                if b & 0x80:
                    if self._cmd:
                        self.errors |= PROTOCOL_ERROR       # command byte inside a command
                    self._cmd = bytearray((b,))
                    if b not in _DATA_LEN:
                        self.errors |= PROTOCOL_ERROR
                        self._cmd.clear()
                        continue
                elif not self._cmd:
                    self.errors |= PROTOCOL_ERROR           # data byte with no command
                    continue
                else:
                    self._cmd.append(b)
                if len(self._cmd) == 1 + _DATA_LEN[self._cmd[0]]:
                    cmd, self._cmd = bytes(self._cmd), bytearray()
                    out += self._execute(cmd)
        return bytes(out)

    def _execute(self, cmd: bytes) -> bytes:
        now = self.clock()
        self.log.append((now, cmd))
        if self.hangup_after is not None and len(self.log) >= self.hangup_after:
            self.hung_up = True
        op = cmd[0]
        if op in (mp.SET_TARGET, mp.SET_SPEED, mp.SET_ACCEL, mp.GET_POSITION) and cmd[1] >= self.channels:
            self.errors |= PROTOCOL_ERROR
            return b""
        if op in (mp.SET_TARGET, mp.SET_SPEED, mp.SET_ACCEL):
            ch, value = cmd[1], cmd[2] | (cmd[3] << 7)
            if op == mp.SET_TARGET:
                self._from[ch], self._t0[ch] = self.position(ch, now), now
                self.targets[ch] = value
            elif op == mp.SET_SPEED:
                self._from[ch], self._t0[ch] = self.position(ch, now), now
                self.speeds[ch] = value
            else:
                self._from[ch], self._t0[ch] = self.position(ch, now), now
                self.accels[ch] = value
            return b""
        if op == mp.GO_HOME:
            self.targets = [0] * self.channels     # home mode "Off"
            return b""
        if self.silent:
            return b""
        if self.garbage:
            return b"\xde\xad\xbe"
        if op == mp.GET_POSITION:
            p = self.position(cmd[1], now)
            return bytes((p & 0xFF, p >> 8))
        if op == mp.GET_MOVING:
            return b"\x01" if self.moving(now) else b"\x00"
        if op == mp.GET_ERRORS:
            e, self.errors = self.errors, 0
            return bytes((e & 0xFF, e >> 8))
        return b""

    # -- inspection for tests --------------------------------------------------
    def commands(self, op: int | None = None) -> list[tuple[float, bytes]]:
        with self._lock:
            return [(t, c) for t, c in self.log if op is None or c[0] == op]


class PtyMaestro:
    """Serves a :class:`MaestroEmulator` on a pseudo-terminal; ``port`` is the slave's path.

    Use as a context manager. The reader thread answers queries as they arrive;
    with ``hangup_after`` it closes the master, so writes on the port fail with EIO.
    """

    def __init__(self, emulator: MaestroEmulator | None = None, **faults):
        self.emu = emulator or MaestroEmulator(**faults)
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.port = os.ttyname(self.slave)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="pty-maestro", daemon=True)
        self._master_open = True
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([self.master], [], [], 0.02)
            except (OSError, ValueError):
                return
            if not ready:
                continue
            try:
                data = os.read(self.master, 256)
            except OSError:
                time.sleep(0.01)        # no slave open right now
                continue
            reply = self.emu.feed(data)
            if reply:
                os.write(self.master, reply)
            if self.emu.hung_up:
                self._close_master()
                return

    def _close_master(self) -> None:
        if self._master_open:
            self._master_open = False
            os.close(self.master)

    def drain(self, quiet_s: float = 0.1, timeout: float = 2.0) -> None:
        """Wait until the reader has taken everything sent: nothing pending and no new command for ``quiet_s``."""
        n, t, end = -1, time.monotonic(), time.monotonic() + timeout
        while time.monotonic() < end:
            pending = self._master_open and bool(select.select([self.master], [], [], 0)[0])
            if pending or len(self.emu.log) != n:
                n, t = len(self.emu.log), time.monotonic()
            elif time.monotonic() - t >= quiet_s:
                return
            time.sleep(0.005)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        if self._master_open:            # take what was written but not yet read, so the log is complete
            try:
                while select.select([self.master], [], [], 0.05)[0]:   # the kernel hands pty data over late
                    data = os.read(self.master, 256)
                    if not data:
                        break
                    self.emu.feed(data)
            except OSError:
                pass
        self._close_master()
        try:
            os.close(self.slave)
        except OSError:
            pass

    def __enter__(self) -> "PtyMaestro":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
