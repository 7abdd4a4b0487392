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
