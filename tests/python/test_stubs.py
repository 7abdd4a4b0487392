"""The shipped .pyi stubs are the ones scripts/make_stubs.py generates from the compiled module."""

import ast
import importlib.util
import pathlib
import subprocess
import sys

import pytest
from conftest import require_module

import rangefuse
from rangefuse import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUBS = ROOT / "python" / "rangefuse" / "_core"


def make_stubs():
    spec = importlib.util.spec_from_file_location("make_stubs", ROOT / "scripts" / "make_stubs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_stubs_are_the_generated_ones():
    require_module("pybind11_stubgen")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "make_stubs.py"), "--check"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "2 stub files match the module" in proc.stdout


def test_the_check_sees_one_changed_line_and_a_missing_file():
    committed = {p.name: p.read_text() for p in STUBS.glob("*.pyi")}
    tools = make_stubs()
    assert tools.differences(committed, dict(committed)) == []
    edited = dict(committed, **{"__init__.pyi": committed["__init__.pyi"].replace("def iou(", "def iou_(", 1)})
    diff = tools.differences(committed, edited)
    assert "+++ generated/__init__.pyi" in diff[1] and any(line.startswith("+def iou_(") for line in diff)
    missing = {"__init__.pyi": committed["__init__.pyi"]}
    assert any(line.startswith("+++ generated/metrics.pyi") for line in tools.differences(missing, committed))


GENERATED = '''import typing

def f(x: typing.Any, y: float = 1.0) -> typing.Any:
    """Docs of f."""

class C:
    def g(self, a: typing.Any) -> typing.Any:
        """Docs of g."""
'''


def test_an_overlay_replaces_defs_and_keeps_their_docstrings():
    overlay = """import typing

@typing.overload
def f(x: float, y: float = 1.0) -> float: ...
@typing.overload
def f(x: list[float], y: float = 1.0) -> list[float]: ...

class C:
    @typing.overload
    def g(self, a: int) -> int: ...
    @typing.overload
    def g(self, a: str) -> str: ...
"""
    merged = make_stubs().apply_overlay(GENERATED, overlay)
    tree = ast.parse(merged)
    functions = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert [ast.unparse(f.returns) for f in functions] == ["float", "list[float]"]
    assert [ast.get_docstring(f) for f in functions] == ["Docs of f.", None]
    methods = [n for n in tree.body[-1].body if isinstance(n, ast.FunctionDef)]
    assert [ast.unparse(m.returns) for m in methods] == ["int", "str"]
    assert [ast.get_docstring(m) for m in methods] == ["Docs of g.", None]


def test_an_overlay_alias_goes_before_the_first_definition_and_must_be_private():
    overlay = (
        "import typing\n\n_Real: typing.TypeAlias = float | int\n\ndef f(x: _Real, y: float = 1.0) -> float: ...\n"
    )
    merged = make_stubs().apply_overlay(GENERATED, overlay)
    body = ast.parse(merged).body
    assert [type(n).__name__ for n in body] == ["Import", "AnnAssign", "FunctionDef", "ClassDef"]
    assert ast.unparse(body[2].args.args[0].annotation) == "_Real"
    with pytest.raises(SystemExit, match="must be private"):
        make_stubs().apply_overlay(GENERATED, overlay.replace("_Real", "Real"))


@pytest.mark.parametrize(
    "overlay",
    [
        "import typing\n@typing.overload\ndef f(x: float) -> float: ...\n",  # y missing
        "import typing\n@typing.overload\ndef f(z: float, y: float = 1.0) -> float: ...\n",  # renamed
        "import typing\n@typing.overload\ndef h(x: float) -> float: ...\n",  # no such function
        "class D:\n    def g(self, a: int) -> int: ...\n",  # no such class
    ],
)
def test_an_overlay_that_does_not_match_the_module_is_refused(overlay):
    with pytest.raises(SystemExit, match="make_stubs: the overlay's"):
        make_stubs().apply_overlay(GENERATED, overlay)


def annotated(tree):
    """(qualified name, annotation text) of every parameter and return in a stub."""

    def walk(body, prefix):
        for node in body:
            if isinstance(node, ast.ClassDef):
                yield from walk(node.body, f"{prefix}{node.name}.")
            elif isinstance(node, ast.FunctionDef):
                a = node.args
                for p in a.posonlyargs + a.args + a.kwonlyargs:
                    if p.annotation is not None:
                        yield f"{prefix}{node.name}({p.arg})", ast.unparse(p.annotation)
                if node.returns is not None:
                    yield f"{prefix}{node.name} ->", ast.unparse(node.returns)

    yield from walk(tree.body, "")


# Where the module's own types are Any: a ROS message (any message class, or a
# dict), the Python-side rangers' estimate tuples and frame columns, and a
# Trajectory's pickled fits.
ANY_ALLOWED = {
    "Pose2D.from_odometry(msg)",
    "Pose3D.from_odometry(msg)",
    "PinholeCamera.from_camera_info(msg)",
    "LaserScan.from_ros(msg)",
    "Trajectory.__getstate__ ->",
    "_RangerPlan.depth_map(options)",
    "_fuse(sources)",
    "_fuse ->",
    "_measure ->",
    "_process_frame ->",
}


def test_the_stubs_name_real_types():
    """No argument or result the bindings convert themselves is left as Any (py::handle's default)."""
    found = set()
    for stub in sorted(STUBS.glob("*.pyi")):
        for name, text in annotated(ast.parse(stub.read_text())):
            scalars = text.replace("numpy.floating[typing.Any]", "").replace("numpy.integer[typing.Any]", "")
            found |= {name} if "typing.Any" in scalars else set()
    assert found == ANY_ALLOWED


def test_every_public_name_is_in_the_stubs():
    tree = ast.parse((STUBS / "__init__.pyi").read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    runtime = {n for n in dir(_core) if not n.startswith("_") and callable(getattr(_core, n))}
    assert runtime <= stubbed, sorted(runtime - stubbed)


def test_no_arg0_signatures():
    for name in dir(_core):
        obj = getattr(_core, name)
        docs = [getattr(obj, "__doc__", "") or ""]
        if isinstance(obj, type):
            docs += [getattr(getattr(obj, m), "__doc__", "") or "" for m in dir(obj) if not m.startswith("__")]
            docs.append(obj.__init__.__doc__ or "")
        for doc in docs:
            assert "arg0" not in doc, name


def test_py_typed_and_the_stubs_are_shipped():
    installed = pathlib.Path(rangefuse.__file__).parent
    assert (installed / "py.typed").exists()
    for name in ("__init__.pyi", "metrics.pyi"):
        assert (installed / "_core" / name).read_text() == (STUBS / name).read_text()
