#!/usr/bin/env bash
# Compile-only check that firmware-protocol/ builds freestanding for the Arduino Due (Cortex-M3):
# no exceptions, no RTTI, no heap. Linking would need newlib's C++ runtime, compiling does not.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cxx=${ARM_CXX:-arm-none-eabi-g++}
count=0
for src in "$here"/*.cpp; do
  "$cxx" -std=c++20 -mcpu=cortex-m3 -mthumb -fno-exceptions -fno-rtti -Os \
    -Wall -Wextra -Wpedantic -Werror -ffreestanding -I"$root" -c "$src" -o "$out/$(basename "$src").o"
  count=$((count + 1))
done
# No heap: the objects must not reference operator new/delete or malloc.
if arm-none-eabi-nm -u "$out"/*.o | grep -E '_Znw|_Znaj|_Zdl|_Zda|malloc|free|__cxa_throw'; then
  echo "cortex-m3 check: heap or exception symbols referenced" >&2
  exit 1
fi
echo "cortex-m3 check: $count translation units compiled for cortex-m3, no heap or exception symbols"
