"""The wheel as C++ users get it: headers and CMake package inside, found as numpy and pybind11 are."""

import os
import pathlib
import shutil
import subprocess
import sys

from conftest import require_or_skip

import rangefuse as rf

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_include_and_cmake_dirs_hold_the_headers_and_the_package():
    include = pathlib.Path(rf.get_include())
    assert (include / "rangefuse" / "rangefuse.hpp").is_file()
    assert (include / "rangefuse" / "distortion.hpp").is_file()
    cmake_dir = pathlib.Path(rf.get_cmake_dir())
    for name in ("rangefuseConfig.cmake", "rangefuseConfigVersion.cmake", "rangefuseCoreTargets.cmake"):
        assert (cmake_dir / name).is_file(), name
    run = [sys.executable, "-m", "rangefuse"]
    assert subprocess.run([*run, "--includes"], capture_output=True, text=True, check=True).stdout.strip() == (
        f"-I{include}"
    )
    assert subprocess.run([*run, "--cmakedir"], capture_output=True, text=True, check=True).stdout.strip() == str(
        cmake_dir
    )


def build_and_run(source: pathlib.Path, target: str, work: pathlib.Path, *defines: str) -> str:
    cmake = shutil.which("cmake")
    require_or_skip(cmake is not None and shutil.which("c++") is not None, "cmake and a C++ compiler are needed")
    build = work / "build"
    subprocess.run([cmake, "-S", str(source), "-B", str(build), f"-Drangefuse_DIR={rf.get_cmake_dir()}", *defines],
                   check=True, capture_output=True, text=True)  # fmt: skip
    subprocess.run([cmake, "--build", str(build)], check=True, capture_output=True, text=True)
    exe = next(p for p in build.rglob(target) if p.is_file() and os.access(p, os.X_OK))
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


def test_a_cpp_consumer_of_the_core_builds_from_the_wheel_without_eigen(tmp_path):
    """tests/consumer_core makes Eigen unfindable, finds the pip-installed package and links rangefuse::core."""
    out = build_and_run(ROOT / "tests" / "consumer_core", "core_consumer", tmp_path)
    assert "distance 302.2529 cm" in out  # the Trajectories paper's triangle-similarity example


def test_a_cpp_consumer_of_the_eigen_layer_builds_from_the_wheel(tmp_path):
    out = build_and_run(ROOT / "tests" / "consumer", "consumer", tmp_path)
    assert "302.2529" in out


def test_a_missing_optional_dependency_fails_in_ci_and_skips_only_elsewhere(tmp_path):
    """conftest's require_module and require_or_skip: CI=true, or make test's RANGEFUSE_REQUIRE_ALL_TESTS=1,
    turns every would-be skip into a failure."""
    shutil.copy(pathlib.Path(__file__).with_name("conftest.py"), tmp_path / "conftest.py")
    (tmp_path / "test_optional.py").write_text(
        "from conftest import require_module, require_or_skip\n"
        "def test_module():\n    require_module('rangefuse_no_such_module')\n"
        "def test_data():\n    require_or_skip(False, 'no such data')\n"
    )
    cases = ({"CI": "true"}, "2 failed"), ({"RANGEFUSE_REQUIRE_ALL_TESTS": "1"}, "2 failed"), ({}, "2 skipped")
    for strict, outcome in cases:
        env = {k: v for k, v in os.environ.items() if k not in ("CI", "RANGEFUSE_REQUIRE_ALL_TESTS")} | strict
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
                              capture_output=True, text=True, env=env, cwd=tmp_path)  # fmt: skip
        assert outcome in done.stdout, done.stdout[-2000:]


def test_the_examples_extra_brings_a_jupyter_front_end():
    """Before: [examples] had a kernel but nothing to open the notebooks with."""
    import importlib.metadata

    extras = importlib.metadata.metadata("rangefuse").get_all("Requires-Dist")
    examples = [r for r in extras if 'extra == "examples"' in r]
    assert any(r.split()[0].startswith(("notebook", "jupyterlab")) for r in examples), examples


def test_the_compile_lines_do_not_hold_the_isolated_build_environment():
    """pip builds each install in a new isolated environment; the build folder's compile lines must not hold
    its path (bindings/CMakeLists.txt copies pybind11's headers), or every install compiles everything again."""
    build = ROOT / "build"
    ninja_files = sorted(build.glob("cp3*/build.ninja"))
    require_or_skip(ninja_files, "no scikit-build-core build folder in build/ (pip install . makes one)")
    includes = [line for line in ninja_files[0].read_text().splitlines() if line.strip().startswith("INCLUDES =")]
    assert includes and all("pip-build-env" not in line for line in includes)
    assert any("/pybind11-include" in line for line in includes)
