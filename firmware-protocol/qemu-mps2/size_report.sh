#!/usr/bin/env bash
# Size report of the linked QEMU image (docs/firmware.md, "Size budget"): flash (vector table, code,
# read-only data, the .data image) and RAM (.data + .bss + the stack, without the RAM disk),
# beside the Arduino Due's 512 KiB flash / 96 KiB RAM, the ten largest symbols, and a check that
# no heap or exception machinery was linked. Exits 1 above a budget.
#   size_report.sh IMAGE.elf FLASH_BUDGET RAM_BUDGET
set -euo pipefail
elf=$1 flash_budget=$2 ram_budget=$3
size_tool=${ARM_SIZE:-arm-none-eabi-size}
nm_tool=${ARM_NM:-arm-none-eabi-nm}
section() { "$size_tool" -A "$elf" | awk -v s="$1" '$1 == s { print $2; f = 1 } END { if (!f) print 0 }'; }
flash=0
for s in .isr_vector .text .ARM.exidx .init_array .data; do flash=$((flash + $(section "$s"))); done
data=$(section .data) bss=$(section .bss) stack=$(section .stack) ramdisk=$(section .ramdisk)
ram=$((data + bss + stack))
echo "qemu image: flash ${flash} B of 524288 B on the Due ($((flash * 100 / 524288)) %), budget ${flash_budget} B"
echo "qemu image: RAM ${ram} B (.data ${data} + .bss ${bss} + stack ${stack}) of 98304 B on the Due ($((ram * 100 / 98304)) %), budget ${ram_budget} B; RAM disk ${ramdisk} B not counted"
echo "qemu image: largest symbols (bytes, section, name):"
"$nm_tool" -S -C --size-sort "$elf" | grep -v -i ' [bB] .*ramdisk' | tail -n 10 |
  while read -r _ size kind name; do printf '  %8d %s %s\n' "$((16#$size))" "$kind" "$name"; done
if "$nm_tool" "$elf" | grep -E ' (malloc|free|_sbrk|_malloc_r|__cxa_throw|__cxa_allocate_exception|_Znwj|_Znaj)$'; then
  echo "qemu image: heap or exception symbols linked" >&2
  exit 1
fi
status=0
if [ "$flash" -gt "$flash_budget" ]; then
  echo "qemu image: flash ${flash} B is over the budget of ${flash_budget} B (docs/firmware.md, 'Size budget')" >&2
  status=1
fi
if [ "$ram" -gt "$ram_budget" ]; then
  echo "qemu image: RAM ${ram} B is over the budget of ${ram_budget} B (docs/firmware.md, 'Size budget')" >&2
  status=1
fi
exit "$status"
