#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests and the tools need.
# Idempotent: apt-get skips what is already installed. Run as root (or with sudo).
set -euo pipefail

packages=(
  # toolchain (mold: the fast linker; ccache: cheap rebuilds across branches and checkouts)
  build-essential cmake ninja-build pkg-config git
  clang clang-format libclang-rt-14-dev mold ccache
  # libraries
  libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libserialport-dev libsqlite3-dev libboost-dev
  libtomlplusplus-dev libyaml-cpp-dev
  # plots (rig allan, calibrate, report), the plain sqlite3 shell for the documented views,
  # and the headless browser that checks the HTML report
  gnuplot-nox sqlite3 chromium
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # unpacks the BROAD trials of tests/data/broad at configure time
  xz-utils
  # the Python module (python/, docs/python.md) and its test with the system python3
  pybind11-dev python3-dev python3-numpy
  # Cortex-M3: the compile check of firmware-protocol/ and the QEMU image (linked with
  # newlib-nano), and QEMU's mps2-an385 board that runs the image in the tests
  gcc-arm-none-eabi libnewlib-arm-none-eabi libnewlib-dev libstdc++-arm-none-eabi-dev
  qemu-system-arm
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
