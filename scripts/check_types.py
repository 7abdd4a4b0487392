"""mypy over the documented usage: the README's Python snippets and tests/typing/strict_usage.py (--strict),
examples/*.py and the rest of tests/typing/.

Each README snippet becomes a module. `np` and `rf` are imported as the first
snippet imports them; the other names a snippet uses without defining (its
inputs: `depth`, `boxes`, a model...) are declared `Any` first, so mypy checks
rangefuse's side of every call. Exits with mypy's status.
"""

from __future__ import annotations

import ast
import builtins
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
IMPORTS = {"np": "numpy", "rf": "rangefuse"}


def free_names(tree: ast.AST) -> list[str]:
    bound, loaded = set(dir(builtins)), []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, ast.arg):
            bound.add(node.arg)
        elif isinstance(node, ast.Name):
            (bound.add(node.id) if isinstance(node.ctx, ast.Store) else loaded.append(node.id))
    return sorted({name for name in loaded if name not in bound})


def readme_modules(out: pathlib.Path) -> list[pathlib.Path]:
    text = (ROOT / "README.md").read_text()
    paths = []
    for k, block in enumerate(re.findall(r"```python\n(.*?)```", text, re.S)):
        tree = ast.parse(block)
        names = free_names(tree)
        # np and rf are what every snippet means by them; the other inputs are the user's.
        imports = [f"import {IMPORTS[name]} as {name}\n" for name in names if name in IMPORTS]
        inputs = [f"{name}: Any = None\n" for name in names if name not in IMPORTS]
        prelude = "from typing import Any\n" + "".join(imports + inputs)
        path = out / f"readme_snippet_{k}.py"
        path.write_text(prelude + block)
        paths.append(path)
    return paths


def main() -> int:
    mypy = [sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-incremental"]
    with tempfile.TemporaryDirectory() as tmp:
        snippets = readme_modules(pathlib.Path(tmp))
        strict_files = [*map(str, snippets), str(ROOT / "tests" / "typing" / "strict_usage.py")]
        strict = subprocess.run([*mypy, "--strict", *strict_files]).returncode  # as a user's typed code
    typing_files = [p for p in sorted((ROOT / "tests" / "typing").glob("*.py")) if p.name != "strict_usage.py"]
    files = sorted((ROOT / "examples").glob("*.py")) + typing_files
    rest = subprocess.run([*mypy, "--check-untyped-defs", *map(str, files)]).returncode
    return strict or rest


if __name__ == "__main__":
    sys.exit(main())
