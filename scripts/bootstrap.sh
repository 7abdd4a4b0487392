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
echo "bootstrap: pip install '.[$extras]' with $("$PYTHON" --version): fetches the Python packages and compiles" \
  "the C++ extension on $CMAKE_BUILD_PARALLEL_LEVEL cores, about a minute on 2 (quiet until it is done)"
start=$SECONDS
"$PYTHON" -m pip install --quiet --disable-pip-version-check ".[$extras]"
echo "bootstrap: installed in $((SECONDS - start)) s"
