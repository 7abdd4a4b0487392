"""Executes every notebook in examples/ and saves it with its outputs, so that figures show without a kernel.

    python scripts/execute_notebooks.py [name.ipynb ...]

Each runs in a temporary directory (what it writes stays out of the tree), as
tests/python/test_notebooks.py runs them; a notebook whose cells fail is not saved.
"""

import pathlib
import sys
import tempfile

import nbclient
import nbformat

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def execute(path: pathlib.Path) -> None:
    notebook = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as work:
        resources = {"metadata": {"path": work}}
        nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3", resources=resources).execute()
    nbformat.validator.normalize(notebook)
    nbformat.write(notebook, path)


def main() -> int:
    names = sys.argv[1:]
    paths = [EXAMPLES / name for name in names] if names else sorted(EXAMPLES.glob("*.ipynb"))
    for path in paths:
        print(f"executing {path.name}", flush=True)
        execute(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
