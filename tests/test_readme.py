"""The README's quick start and CI run the same commands."""

from __future__ import annotations

import re
import subprocess
import sys

from tests.conftest import REPO


def _quickstart() -> list[str]:
    text = (REPO / "README.md").read_text()
    block = re.search(r"<!-- quickstart -->\s*```bash\n(.*?)```", text, re.S)
    assert block, "README.md has no quick-start block"
    return [line for line in block.group(1).splitlines() if line.strip() and not line.startswith("#")]


def test_quickstart_is_two_commands_and_ci_runs_both():
    install_demo, test = _quickstart()
    assert "lfd demo" in install_demo and "pytest" in test
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    for command in (install_demo, test):
        assert command in ci, f".ci/run does not run the README's command {command!r}"
    assert any("LFD_CACHE_DIR" in line and "mktemp" in line for line in ci), "CI must start from an empty lfd cache"


HEAVY = ("torch", "mujoco", "cv2", "mediapipe", "lerobot", "rerun", "numpy", "scipy")


def test_help_imports_nothing_heavy_and_lists_verbs():
    """`lfd --help` stays instant because building the parser imports no heavy module."""
    code = ("import sys, io, contextlib\nfrom lfd.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()) as f:\n"
            "    try: main(['--help'])\n    except SystemExit: pass\n"
            f"print([m for m in {HEAVY!r} if m in sys.modules]); print(f.getvalue())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.splitlines()[0] == "[]", out.splitlines()[0]
    for verb in ("demo", "sim"):
        assert f"    {verb}" in out
