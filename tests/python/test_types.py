"""mypy accepts the documented usage: the README's snippets, the examples and tests/typing/."""

import pathlib
import subprocess
import sys

from conftest import require_module

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_mypy_passes_on_the_documented_usage():
    require_module("mypy")
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "check_types.py")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("Success: no issues found") == 2  # the README under --strict, then the rest
