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
    return [[name for name, _, _ in params] for params, _ in runtime_signatures(obj)]


def split_top_level(text):
    """The comma-separated parts of text, commas inside brackets kept."""
    depth, current, parts = 0, "", []
    for ch in text:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += ch
    if current.strip():
        parts.append(current)
    return [p.strip() for p in parts]


def runtime_signatures(obj):
    """[(params [(name, annotation, default text or None)], return annotation)] from pybind11's
    signature lines, one per overload (self, * and / left out)."""
    doc, name = obj.__doc__ or "", obj.__name__
    out = []
    for params, returns in re.findall(rf"^(?:\d+\. )?{re.escape(name)}\((.*)\) -> (.*)$", doc, flags=re.M):
        rows = []
        for part in split_top_level(params):
            if part in ("*", "/"):
                continue
            param, _, rest = part.partition(":")
            annotation, _, default = rest.partition("=")
            if param.strip() != "self":
                rows.append((param.strip(), annotation.strip(), default.strip() or None))
        out.append((rows, returns.strip()))
    return out


def stub_defaults(node):
    """{parameter: default expression} of a stub function (ast nodes)."""
    args = node.args
    positional = args.posonlyargs + args.args
    defaults = dict(zip([a.arg for a in positional[len(positional) - len(args.defaults) :]], args.defaults))
    defaults.update({a.arg: d for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None})
    return defaults


def literal(text):
    """A default's value (inf and nan as floats); the text itself when it is no literal."""
    if text in ("inf", "nan", "-inf"):
        return float(text)
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


# What the stub may say where the module names a type: the stub may be narrower
# (a scalar where the binding also takes an int), never of another kind.
ACCEPTED = {
    "bool": {"bool", "Literal[True]", "Literal[False]"},
    "typing.SupportsFloat | typing.SupportsIndex": {"float", "Scalar"},
    "typing.SupportsInt | typing.SupportsIndex": {"int"},
    "str": {"str"},
    "None": {"None"},
    "float": {"float"},
    "int": {"int"},
    "numpy.typing.NDArray[numpy.float64]": {"NDArray[np.float64]", "Array"},
}


def annotation_matches(runtime, stub):
    """Whether a stub annotation says what the module's signature says (object: unchecked)."""
    if runtime == "object":
        return True
    if runtime.startswith("typing.Annotated[numpy.typing.ArrayLike"):
        return "ArrayLike" in stub or stub in ("float", "Scalar", "int")
    if runtime.startswith("collections.abc.Sequence"):
        return stub.startswith(("list[", "tuple[", "Sequence["))
    if runtime.startswith("rangefuse._core."):
        return runtime.removeprefix("rangefuse._core.") in stub
    if runtime in ACCEPTED:
        return stub in ACCEPTED[runtime]
    return True  # tuples, lists and dicts: the stub is more precise than the module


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


def stubbed_callables():
    """(label, stub function node, runtime object) of every stubbed function and method with a signature."""
    functions, classes = stub_definitions()
    for name, node in functions.items():
        if not any(getattr(d, "id", "") == "overload" for d in node.decorator_list):
            yield name, node, getattr(_core, name)
    for class_name, class_node in classes.items():
        for item in class_node.body:
            is_property = isinstance(item, ast.FunctionDef) and any(
                getattr(d, "id", "") == "property" for d in item.decorator_list
            )
            overloaded = isinstance(item, ast.FunctionDef) and any(
                getattr(d, "id", "") == "overload" for d in item.decorator_list
            )
            if isinstance(item, ast.FunctionDef) and not is_property and not overloaded:
                runtime = getattr(getattr(_core, class_name), item.name)
                if not inspect.isfunction(runtime):
                    yield f"{class_name}.{item.name}", item, runtime


def test_defaults_match():
    """Every default in the stubs is the module's own (None, numbers, strings, flags)."""
    checked, wrong = 0, []
    for label, node, runtime in stubbed_callables():
        signatures = runtime_signatures(runtime)
        if len(signatures) != 1:
            continue  # overloads: their defaults differ per overload
        defaults = {n: literal(d) for n, _, d in signatures[0][0] if d is not None}
        stubbed = stub_defaults(node)
        if set(stubbed) != set(defaults):
            wrong.append(f"{label}: defaults of {sorted(set(stubbed) ^ set(defaults))} on one side only")
        for name, expression in stubbed.items():
            if name not in defaults or (isinstance(expression, ast.Constant) and expression.value is ...):
                continue
            stub_value = literal(ast.unparse(expression))
            if isinstance(defaults[name], str) and not isinstance(stub_value, str):
                continue  # an enum or object default the module prints by repr
            if stub_value != defaults[name]:
                wrong.append(f"{label}({name}=...): stub {stub_value!r}, module {defaults[name]!r}")
            checked += 1
    assert not wrong, "\n".join(wrong)
    assert checked > 50, checked  # 76 when written: the check reads the signatures at all


def test_types_match_where_the_module_names_them():
    """Parameters and returns whose type the binding states (float, int, bool, str, a class, None)."""
    checked, wrong = 0, []
    for label, node, runtime in stubbed_callables():
        signatures = runtime_signatures(runtime)
        if len(signatures) != 1:
            continue
        params, returns = signatures[0]
        annotations = {a.arg: ast.unparse(a.annotation) for a in node.args.args + node.args.kwonlyargs if a.annotation}
        for name, annotation, _ in params:
            if not annotation_matches(annotation, annotations.get(name, "")):
                wrong.append(f"{label}({name}): stub {annotations.get(name)}, module {annotation}")
            checked += annotation != "object"
        if node.name != "__init__" and node.returns is not None:
            if not annotation_matches(returns, ast.unparse(node.returns)):
                wrong.append(f"{label}: stub -> {ast.unparse(node.returns)}, module -> {returns}")
            checked += returns != "object"
    assert not wrong, "\n".join(wrong)
    assert checked > 100, checked
