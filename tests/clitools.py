"""Running the ``handcad`` command as a user would, for the fault tests: one process per call, and (when
the tests run as root) without the capabilities that let root write into read-only folders."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time


def unprivileged_prefix() -> list[str]:
    """A command prefix under which file permissions apply (root keeps its uid but loses DAC override)."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        return None
    return [setpriv, "--bounding-set=-dac_override,-dac_read_search"]


def run(*args, unprivileged: bool = False, timeout: float = 300, **kw) -> subprocess.CompletedProcess:
    """``python -m handcad ARGS``; ``.seconds`` is its wall time."""
    prefix = unprivileged_prefix() if unprivileged else []
    if prefix is None:
        import pytest
        pytest.skip("running as root without setpriv: permissions cannot be tested")
    t0 = time.perf_counter()
    r = subprocess.run([*prefix, sys.executable, "-m", "handcad", *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, **kw)
    r.seconds = time.perf_counter() - t0
    return r


def one_error_line(r, code: int = 2, *needles: str) -> str:
    """Assert the run failed with ``code`` and exactly one stderr line holding every needle, no traceback."""
    assert r.returncode == code, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def tree(folder) -> dict:
    """Every file below ``folder`` (hidden ones too) with its bytes: to show nothing changed or was left."""
    from pathlib import Path
    folder = Path(folder)
    return {p.relative_to(folder).as_posix(): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def default_sigint():
    """Popen(preexec_fn=...): the child takes Ctrl-C as a terminal would. A shell starts a background job with
    SIGINT ignored and a child inherits that, so a test that sends SIGINT would otherwise depend on how the
    suite was started (``make test &`` in a script: the command never sees it)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_DFL)
