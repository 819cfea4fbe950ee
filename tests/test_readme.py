"""Issue 12, item 4: the README's examples, run in order, exactly as printed, on a fresh clone.

Every ``sh`` block runs in one bash (``set -euo pipefail``) from the clone's top
folder, except a block right after ``<!-- readme-test: skip (reason) -->``
(hardware, the test suite itself, long benchmarks). The clone gets a ``.venv``
made from this test's environment (the clone's own handcad first on its path),
so nothing is downloaded; the ``make`` targets see it installed.
"""
import os
import re
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

from clitools import tree

ROOT = Path(__file__).resolve().parent.parent
SKIP = re.compile(r"^<!-- readme-test: skip \((.+)\) -->$")


def blocks(text: str) -> list[tuple[str | None, str]]:
    """``(skip reason or None, code)`` of every ``sh`` block, in order."""
    out, lines, i, last = [], text.splitlines(), 0, ""
    while i < len(lines):
        if lines[i].strip() == "```sh":
            j = lines.index("```", i + 1)
            m = SKIP.match(last.strip())
            out.append((m.group(1) if m else None, "\n".join(lines[i + 1:j])))
            i, last = j + 1, ""
            continue
        if lines[i].strip():
            last = lines[i]
        i += 1
    return out


def test_blocks_are_found_and_skips_say_why():
    found = blocks((ROOT / "README.md").read_text())
    assert len([b for b in found if b[0] is None]) >= 6
    assert all(reason for reason, _ in found if reason is not None)
    run_text = "\n".join(code for reason, code in found if reason is None)
    assert "--port" not in run_text and "serial:" not in run_text          # hardware lines are all skipped
    for needle in ("make parts", "source .venv/bin/activate", "handcad export --params out/adult/opt.json",
                   "handcad batch", "--source synth", "--simulate", "--key-file"):
        assert needle in run_text


def _venv(clone: Path) -> Path:
    venv = clone / ".venv"
    subprocess.run([getattr(sys, "_base_executable", sys.executable), "-m", "venv", "--without-pip", str(venv)],
                   check=True)
    purelib = Path(subprocess.run([venv / "bin" / "python", "-c", "import sysconfig; print(sysconfig.get_paths()"
                                   "['purelib'])"], capture_output=True, text=True, check=True).stdout.strip())
    ours = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (purelib / "_readme_test.pth").write_text(f"{clone}\n" + "".join(f"import site; site.addsitedir({p!r})\n"
                                                                     for p in ours))
    script = venv / "bin" / "handcad"
    script.write_text(f"#!{venv / 'bin' / 'python'}\nimport sys\nfrom handcad.cli import main\n"   # as pip writes it
                      "if __name__ == '__main__':\n    sys.exit(main())\n")
    script.chmod(0o755)
    (venv / ".installed").touch()
    return venv


@pytest.mark.slow
@pytest.mark.long
def test_readme_examples_run_on_a_fresh_clone(tmp_path):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    clone = tmp_path / "handcad"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    _venv(clone)
    script = "set -euo pipefail\nset -x\n" + "\n".join(code for reason, code in
                                                       blocks((clone / "README.md").read_text()) if reason is None)
    path = os.pathsep.join(p for p in os.environ["PATH"].split(os.pathsep) if not p.endswith(os.path.join(".venv", "bin")))
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")} | {"PATH": path}
    r = subprocess.run(["bash", "-c", script], cwd=clone, env=env, capture_output=True, text=True, timeout=1500)
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-5000:]}"
    assert f"handcad {__import__('handcad').__version__}" in r.stdout
    assert str(clone / "handcad") in subprocess.run(
        [clone / ".venv" / "bin" / "python", "-c", "import handcad; print(handcad.__file__)"],
        capture_output=True, text=True, env=env, cwd=tmp_path).stdout       # the clone's code ran
    # make parts, then export its own opt.json: every file byte-identical
    adult, mine = tree(clone / "out" / "adult"), tree(clone / "out" / "mine")
    assert len(adult) > 40 and adult == mine
    assert (clone / "out" / "clinic" / "anna" / "manifest.json").exists()
    assert "ok" in (clone / "out" / "clinic" / "summary.csv").read_text()
