"""Where the wheel keeps the C++ headers and the CMake package, as numpy and pybind11 report theirs."""

from __future__ import annotations

import os

_HERE = os.path.dirname(os.path.abspath(__file__))


def get_include() -> str:
    """The directory holding ``rangefuse/*.hpp``: add it to the include path (``-I``)."""
    return os.path.join(_HERE, "include")


def get_cmake_dir() -> str:
    """The directory holding ``rangefuseConfig.cmake``: pass it as ``-Drangefuse_DIR=...``.

    It defines ``rangefuse::core`` (no dependencies) and, where Eigen 3.4 is
    found, ``rangefuse::rangefuse`` (the core plus the Eigen layer).
    """
    return os.path.join(_HERE, "share", "cmake", "rangefuse")
