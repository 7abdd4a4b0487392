"""Generate the type stubs of rangefuse._core from the compiled module (make stubs).

    python scripts/make_stubs.py           write python/rangefuse/_core/*.pyi
    python scripts/make_stubs.py --check   exit 1, with a diff, when they differ

pybind11-stubgen reads the module's signatures, whose types the bindings state
(bindings/py_types.hpp). A signature has one return type, so the overloads it
cannot state (a scalar in gives a float out, a flag selects a tuple) are kept in
scripts/stubs/: each overlay def replaces the generated def of the same name,
keeping its docstring (on the first overload), and must take the same parameters. An overlay class with
bases replaces the generated class; one without patches its methods. The overlay's private type aliases
(``_Name: typing.TypeAlias = ...``) go before the generated module's first class or function.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
TARGET = ROOT / "python" / "rangefuse" / "_core"
OVERLAYS = ROOT / "scripts" / "stubs"
HEADER = "# Generated from the compiled module by scripts/make_stubs.py (make stubs): edit the bindings, not this.\n"


def parameters(node: ast.FunctionDef) -> list[tuple[str, str]]:
    """(kind, name) of each parameter, in order."""
    a = node.args
    rows = [("positional", p.arg) for p in a.posonlyargs + a.args]
    rows += [("*", a.vararg.arg)] if a.vararg else []
    rows += [("keyword", p.arg) for p in a.kwonlyargs]
    return rows + ([("**", a.kwarg.arg)] if a.kwarg else [])


def first_line(node: ast.AST) -> int:
    decorators = getattr(node, "decorator_list", [])
    return min([node.lineno, *(d.lineno for d in decorators)])


def segment(lines: list[str], node: ast.AST) -> list[str]:
    return lines[first_line(node) - 1 : node.end_lineno]


def docstring_lines(lines: list[str], node: ast.FunctionDef) -> list[str]:
    first = node.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        return lines[first.lineno - 1 : first.end_lineno]
    return []


def overloads_text(overlay_lines: list[str], group: list[ast.FunctionDef], doc: list[str]) -> list[str]:
    """The overlay's overloads of one function, the first with the generated docstring as its body."""
    out: list[str] = []
    for node in group:
        text = segment(overlay_lines, node)
        if doc and text[-1].rstrip().endswith("..."):
            text = [*text[:-1], text[-1].rstrip()[:-3].rstrip() + "\n", *doc]
            doc = []
        out += text
    return out


def functions_by_name(body: list[ast.stmt]) -> dict[str, list[ast.FunctionDef]]:
    groups: dict[str, list[ast.FunctionDef]] = {}
    for node in body:
        if isinstance(node, ast.FunctionDef):
            groups.setdefault(node.name, []).append(node)
    return groups


def function_edits(where: str, generated_body, overlay_body, lines, overlay_lines):
    """(first line, last line, new lines) replacing each generated function the overlay overloads."""
    generated = functions_by_name(generated_body)
    edits = []
    for name, group in functions_by_name(overlay_body).items():
        if len(generated.get(name, [])) != 1:
            raise SystemExit(f"make_stubs: the overlay's {where}{name} is not one function of the module")
        target = generated[name][0]
        for node in group:
            if parameters(node) != parameters(target):
                raise SystemExit(
                    f"make_stubs: the overlay's {where}{name} takes {parameters(node)}, the module {parameters(target)}"
                )
        new = overloads_text(overlay_lines, group, docstring_lines(lines, target))
        edits.append((first_line(target), target.end_lineno, new))
    return edits


def apply_overlay(text: str, overlay: str) -> str:
    lines, overlay_lines = text.splitlines(keepends=True), overlay.splitlines(keepends=True)
    tree, overlay_tree = ast.parse(text), ast.parse(overlay)
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    edits = function_edits("", tree.body, overlay_tree.body, lines, overlay_lines)
    for node in overlay_tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        if node.name not in classes:
            raise SystemExit(f"make_stubs: the overlay's class {node.name} is not in the module")
        target = classes[node.name]
        if node.bases:
            edits.append((first_line(target), target.end_lineno, segment(overlay_lines, node)))
        else:
            edits += function_edits(f"{node.name}.", target.body, node.body, lines, overlay_lines)
    aliases = [node for node in overlay_tree.body if isinstance(node, ast.AnnAssign)]
    if aliases:
        first_def = next(n for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef)))
        edits.append((first_line(first_def), first_line(first_def) - 1, [*alias_lines(overlay_lines, aliases), "\n"]))
    for first, last, new in sorted(edits, reverse=True):
        lines[first - 1 : last] = new
    return "".join(lines)


def alias_lines(overlay_lines: list[str], aliases: list[ast.AnnAssign]) -> list[str]:
    """The overlay's private type aliases, as written."""
    out: list[str] = []
    for node in aliases:
        if not (isinstance(node.target, ast.Name) and node.target.id.startswith("_")):
            raise SystemExit(f"make_stubs: the overlay's alias {ast.unparse(node.target)} must be private (_Name)")
        out += segment(overlay_lines, node)
    return out


def ruff(*args: str) -> None:
    """The repository's ruff, with its configuration, wherever the files are."""
    config = str(ROOT / "pyproject.toml")
    subprocess.run([sys.executable, "-m", "ruff", args[0], "--config", config, "--quiet", *args[1:]], check=True)


def generate(out: pathlib.Path) -> None:
    """The stubs of rangefuse._core (and its metrics submodule) into out/, overlaid and formatted."""
    with tempfile.TemporaryDirectory() as tmp:
        command = [sys.executable, "-m", "pybind11_stubgen", "rangefuse._core", "-o", tmp, "--exit-code"]
        subprocess.run(command, check=True, cwd=tmp)
        for path in sorted((pathlib.Path(tmp) / "rangefuse" / "_core").glob("*.pyi")):
            text = path.read_text()
            overlay = OVERLAYS / ("_core.pyi" if path.name == "__init__.pyi" else path.name)
            if overlay.exists():
                text = apply_overlay(text, overlay.read_text())
            text = "".join(line.rstrip() + "\n" for line in text.splitlines())  # docstrings' blank lines
            (out / path.name).write_text(HEADER + text)
    files = [str(p) for p in sorted(out.glob("*.pyi"))]
    ruff("check", "--fix", *files)
    ruff("format", *files)


def differences(committed: dict[str, str], fresh: dict[str, str]) -> list[str]:
    """A unified diff of {file name: text} of the committed stubs against the generated ones."""
    diff: list[str] = []
    for name in sorted(set(fresh) | set(committed)):
        diff += difflib.unified_diff(
            committed.get(name, "").splitlines(keepends=True),
            fresh.get(name, "").splitlines(keepends=True),
            f"committed/{name}",
            f"generated/{name}",
        )
    return diff


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the committed stubs instead of writing")
    check = parser.parse_args().check
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp)
        generate(out)
        fresh = {p.name: p.read_text() for p in out.glob("*.pyi")}
    committed = {p.name: p.read_text() for p in TARGET.glob("*.pyi")} if TARGET.is_dir() else {}
    if check:
        diff = differences(committed, fresh)
        if diff:
            sys.stdout.writelines(diff)
            print("make_stubs: the committed stubs differ from the module's: run `make stubs` and commit them")
            return 1
        print(f"make_stubs: {len(fresh)} stub files match the module")
        return 0
    TARGET.mkdir(exist_ok=True)
    for name in set(committed) - set(fresh):
        (TARGET / name).unlink()
    for name, text in fresh.items():
        (TARGET / name).write_text(text)
    print(f"make_stubs: wrote {', '.join(sorted(fresh))} in {TARGET.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
