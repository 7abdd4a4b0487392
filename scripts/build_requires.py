"""Prints pyproject.toml's [build-system] requires, one a line, for a build without pip's isolation.

Used by scripts/bootstrap.sh, so that the requirements live in pyproject.toml alone.
"""

import ast
import pathlib
import re
import sys

text = (pathlib.Path(__file__).resolve().parent.parent / "pyproject.toml").read_text()
try:
    import tomllib  # Python 3.11+

    requires = tomllib.loads(text)["build-system"]["requires"]
except ImportError:  # Python 3.9 and 3.10: the one line that holds the list
    line = re.search(r"^requires\s*=\s*(\[.*?\])", text, re.MULTILINE)
    if line is None:
        sys.exit("build_requires.py: no [build-system] requires in pyproject.toml")
    requires = ast.literal_eval(line.group(1))
print("\n".join(requires))
