#!/usr/bin/env bash
# Installs what rangefuse needs on a Debian 12 or 13 machine, then the package.
#   scripts/bootstrap.sh plot   the demo: Eigen from Debian, then pip install '.[plot]'
#   scripts/bootstrap.sh dev    the tests: also Catch2, the Cortex-M4 toolchain, '.[dev]'
# Debian packages are installed only when missing; PYTHON picks the interpreter.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
extras=${1:-plot}

debs=(libeigen3-dev g++)
if [[ $extras == *dev* ]]; then
  # Catch2, the Cortex-M4 toolchain and an emulated Cortex-M4 board (QEMU), clang's libFuzzer, OpenCV for the C++
  # adapter example, and OpenCV's sample data (Aloe, vtest.avi) for the tests.
  debs+=(catch2 gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm make clang libclang-rt-dev libopencv-dev opencv-doc)
fi

missing=()
for deb in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$deb" 2>/dev/null | grep -q "install ok installed" || missing+=("$deb")
done
if ((${#missing[@]})); then
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  echo "bootstrap: installing Debian packages: ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# scikit-build-core's build runs one compile per core (ninja); make and cmake --build read this.
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}
start=$SECONDS
# The build's own requirements (pyproject.toml's [build-system]) and its tools
# go into this environment, and the package is built without pip's isolation:
# the build folder build/<wheel tag> keeps its compiled objects from one run
# to the next, so that a second `make demo` (or `make test`) with nothing
# changed compiles nothing, where an isolated build compiled everything anew.
mapfile -t build_requires < <("$PYTHON" scripts/build_requires.py)
"$PYTHON" -m pip install --quiet --disable-pip-version-check "${build_requires[@]}" "cmake>=3.20" ninja
echo "bootstrap: pip install '.[$extras]' with $("$PYTHON" --version): fetches the Python packages and compiles" \
  "the C++ extension on $CMAKE_BUILD_PARALLEL_LEVEL cores, about a minute on 2 the first time and seconds when" \
  "nothing changed (quiet until it is done)"
"$PYTHON" -m pip install --quiet --disable-pip-version-check --no-build-isolation ".[$extras]"
echo "bootstrap: installed in $((SECONDS - start)) s"
