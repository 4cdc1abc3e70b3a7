#!/usr/bin/env bash
# Compile-only check that firmware-protocol/ builds freestanding for the Arduino Due (Cortex-M3):
# no exceptions, no RTTI, no heap. Compiles every .cpp below firmware-protocol/ (subfolders
# included, except the board code: the Arduino sketch adapter arduino/, built only by the Arduino
# IDE, and the QEMU image qemu-mps2/, linked by its own build) with the
# project's warning set, then reports code (.text, which includes .rodata) and static RAM
# (.data + .bss) per object and in total with arm-none-eabi-size. Linking would need newlib's
# C++ runtime; compiling does not. Run by scripts/test.sh.
#   ARM_CXX / ARM_SIZE / ARM_NM override the tools; -v prints the per-object table.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cxx=${ARM_CXX:-arm-none-eabi-g++}
size_tool=${ARM_SIZE:-arm-none-eabi-size}
nm_tool=${ARM_NM:-arm-none-eabi-nm}
verbose=0
[ "${1:-}" = "-v" ] && verbose=1

mapfile -t sources < <(cd "$here" && find . -name '*.cpp' -not -path './arduino/*' -not -path './qemu-mps2/*' | sort)
if [ "${#sources[@]}" -eq 0 ]; then
  echo "cortex-m3 check: no sources in $here" >&2
  exit 1
fi
objects=()
for rel in "${sources[@]}"; do
  rel=${rel#./}
  obj="$out/${rel//\//__}.o"
  "$cxx" -std=c++20 -mcpu=cortex-m3 -mthumb -fno-exceptions -fno-rtti -Os -ffreestanding \
    -ffunction-sections -fdata-sections \
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wold-style-cast \
    -Wcast-align -Wnon-virtual-dtor -Woverloaded-virtual -Wdouble-promotion -Werror \
    -I"$root" -c "$here/$rel" -o "$obj"
  objects+=("$obj")
done
# No heap: the objects must not reference operator new/delete or malloc, nor throw.
if "$nm_tool" -u "${objects[@]}" | grep -E '_Znw|_Zna|_Zdl|_Zda|\bmalloc\b|\bfree\b|__cxa_throw|__cxa_allocate'; then
  echo "cortex-m3 check: heap or exception symbols referenced" >&2
  exit 1
fi
# Berkeley format: text data bss dec hex filename; -t adds a TOTALS line.
sizes=$("$size_tool" -t "${objects[@]}")
if [ "$verbose" -eq 1 ]; then
  echo "$sizes" | sed "s|$out/||; s|__|/|g"
fi
read -r text data bss _ < <(echo "$sizes" | tail -n 1)
echo "cortex-m3 check: ${#objects[@]} translation units compiled for cortex-m3, no heap or exception symbols"
echo "cortex-m3 size: code (.text+.rodata) ${text} B, static RAM (.data+.bss) $((data + bss)) B" \
  "(unlinked objects; the Due has 512 KiB flash, 96 KiB RAM)"
