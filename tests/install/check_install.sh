#!/usr/bin/env bash
# Installs a configured and built imurig tree into a scratch prefix, then configures, builds and
# runs tests/install/consumer against it with find_package(imurig), and runs the installed `rig`
# (its --version, and a shipped campaign found beside it). Usage: check_install.sh BUILD_DIR SRC_DIR
set -euo pipefail
build_dir=$1
src_dir=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/imurig-install.XXXXXX")
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
for f in lib/cmake/imurig/imurigConfig.cmake include/imurig/estimators/registry.hpp bin/rig \
         share/imurig/sequences/smoke.toml share/doc/imurig/LICENSE; do
  [ -e "$work/prefix/$f" ] || { echo "check_install: $f was not installed"; exit 1; }
done

cmake -S "$src_dir/tests/install/consumer" -B "$work/build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/imurig_consumer"

"$work/prefix/bin/rig" --version
# The installed rig reads the campaigns installed beside it, not the source tree's.
"$work/prefix/bin/rig" plan smoke | grep -q "$work/prefix/share/imurig/sequences/smoke.toml" ||
  { echo "check_install: the installed rig did not read share/imurig/sequences/smoke.toml"; exit 1; }
echo "check_install: ok"
