"""What the servo and EMG commands share: the error line, the calibration with its warnings, and
SIGTERM/SIGHUP handled like Ctrl-C (so the hand's safe pose is sent)."""
from __future__ import annotations

import contextlib
import sys


def err(msg: str) -> None:
    print(f"handcad: {msg}", file=sys.stderr)


def load_calibration_warned(path):
    """calibration.json, its warnings printed to stderr."""
    from handcad.control.calibration_io import load_calibration

    cal = load_calibration(path)
    for w in cal.warnings:
        err(f"warning: {w}")
    return cal


@contextlib.contextmanager
def sigterm_as_interrupt():
    """SIGTERM (and SIGHUP) behave like Ctrl-C while the hand is driven, so the safe pose is sent."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise KeyboardInterrupt

    old = {}
    for sig in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)):
        if sig is not None:
            old[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
