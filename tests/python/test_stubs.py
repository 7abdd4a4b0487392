"""The shipped .pyi stubs stay in step with the compiled module."""

import ast
import inspect
import pathlib
import re

import rangefuse
from rangefuse import _core

STUB = pathlib.Path(rangefuse.__file__).with_name("_core.pyi")


def stub_tree():
    return ast.parse(STUB.read_text())


def stub_params(node):
    args = node.args
    names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
    return [n for n in names if n != "self"]


def runtime_params(obj):
    """Parameter names from pybind11's signature line(s), one list per overload."""
    if inspect.isfunction(obj):  # a Python-level addition such as from_camera_info
        return [[name for name in inspect.signature(obj).parameters if name != "self"]]
    doc = obj.__doc__ or ""
    name = obj.__name__
    signatures = re.findall(rf"^(?:\d+\. )?{re.escape(name)}\((.*)\) ->", doc, flags=re.M)
    result = []
    for signature in signatures:
        depth, current, params = 0, "", []
        for ch in signature:
            depth += ch in "([{"
            depth -= ch in ")]}"
            if ch == "," and depth == 0:
                params.append(current)
                current = ""
            else:
                current += ch
        if current.strip():
            params.append(current)
        names = [p.split(":")[0].split("=")[0].strip() for p in params]
        result.append([n for n in names if n not in ("self", "*", "/")])
    return result


def stub_definitions():
    tree = stub_tree()
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    return functions, classes


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_every_module_name_is_stubbed_and_vice_versa():
    functions, classes = stub_definitions()
    runtime = public(n for n in dir(_core) if callable(getattr(_core, n)))
    assert runtime == public(functions) | public(classes)


def test_function_parameters_match():
    functions, _ = stub_definitions()
    for name, node in functions.items():
        assert [stub_params(node)] == runtime_params(getattr(_core, name))[:1], name


def test_class_members_and_parameters_match():
    _, classes = stub_definitions()
    for class_name, class_node in classes.items():
        cls = getattr(_core, class_name)
        members = {}
        for item in class_node.body:
            if isinstance(item, ast.FunctionDef):
                members.setdefault(item.name, item)
            elif isinstance(item, ast.AnnAssign):
                members[item.target.id] = None
        if any(getattr(base, "id", "") == "NamedTuple" for base in class_node.bases):
            members.update(dict.fromkeys(public(dir(tuple))))  # count, index
        assert public(members) == public(dir(cls)), class_name
        for name, node in members.items():
            if node is None or any(getattr(d, "id", "") == "property" for d in node.decorator_list):
                continue
            runtime = runtime_params(getattr(cls, name))
            assert runtime, f"{class_name}.{name} has no signature"
            assert stub_params(node) == runtime[0], f"{class_name}.{name}"


def test_no_arg0_signatures():
    for name in dir(_core):
        obj = getattr(_core, name)
        docs = [getattr(obj, "__doc__", "") or ""]
        if isinstance(obj, type):
            docs += [getattr(getattr(obj, m), "__doc__", "") or "" for m in dir(obj) if not m.startswith("__")]
            docs.append(obj.__init__.__doc__ or "")
        for doc in docs:
            assert "arg0" not in doc, name


def test_py_typed_is_shipped():
    assert STUB.with_name("py.typed").exists()


def test_metrics_stub_matches_the_metrics_module():
    tree = ast.parse(STUB.with_name("metrics.pyi").read_text())
    stubbed = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    runtime = public(n for n in dir(_core.metrics) if callable(getattr(_core.metrics, n)))
    assert runtime == public(stubbed)
    assert set(rangefuse.metrics.__all__) == runtime
    for name, node in stubbed.items():
        assert [stub_params(node)] == runtime_params(getattr(_core.metrics, name))[:1], name
