"""The README's Python snippets run as pasted: each alone, in a fresh interpreter, with nothing given.

Every snippet imports what it uses and makes its own small inputs, so a
newcomer can paste any one of them. scripts/check_types.py has mypy check the
same snippets (--strict); this runs them, so a renamed argument or a changed
return in the README fails here.
"""

from __future__ import annotations

import ast
import importlib.util
import os
import pathlib
import re
import subprocess
import sys

import pytest
from conftest import require_module

ROOT = pathlib.Path(__file__).resolve().parents[2]


def snippets() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def names_used_before_bound(block: str) -> list[str]:
    """The names a snippet loads that neither it (by assignment, import, def or argument) nor Python binds."""
    spec = importlib.util.spec_from_file_location("check_types", ROOT / "scripts" / "check_types.py")
    check_types = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check_types)
    return check_types.free_names(ast.parse(block))


def test_the_readme_has_its_snippets():
    assert len(snippets()) >= 5


@pytest.mark.parametrize("index", range(len(snippets())))
def test_the_readme_snippet_defines_every_name_it_uses(index):
    """Before: 5 of 5 snippets used rf, math, disparity, depth_map... that only the tests defined."""
    assert names_used_before_bound(snippets()[index]) == []


@pytest.mark.parametrize("index", range(len(snippets())))
def test_the_readme_snippet_runs_alone_in_a_fresh_interpreter(index, tmp_path):
    require_module("matplotlib")  # the pipeline snippet plots, as the README says, with ".[plot]"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run([sys.executable, "-c", snippets()[index]], cwd=tmp_path, env=env, capture_output=True,
                            text=True, timeout=300)  # fmt: skip
    assert result.returncode == 0, f"README.md python snippet {index}:\n{result.stderr}"
