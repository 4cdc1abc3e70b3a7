/* Linker script of the imurig QEMU image for mps2-an385 (docs/firmware.md, "The QEMU image").
 * Memory map from ARM AN385 and QEMU's hw/arm/mps2.c:
 *   0x00000000  4 MB ZBT SSRAM1: code and read-only data (the Due's flash role; QEMU loads the
 *               ELF here and the core boots from the vector table at 0)
 *   0x20000000  4 MB ZBT SSRAM2&3: .data, .bss, the stack (the Due's SRAM role)
 *   0x21000000 16 MB PSRAM: the RAM disk (recordings), NOLOAD, not counted as the image's RAM
 */
MEMORY
{
  CODE  (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
  PSRAM (rw)  : ORIGIN = 0x21000000, LENGTH = 16M
}

STACK_SIZE = 16K;
RAMDISK_SIZE = 8M;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > CODE

  .text : {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > CODE

  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE

  .init_array : {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE

  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_bottom = .;
    . = . + STACK_SIZE;
    __stack_top = .;
  } > RAM

  .ramdisk (NOLOAD) : {
    . = ALIGN(4096);
    __ramdisk_start = .;
    . = . + RAMDISK_SIZE;
    __ramdisk_end = .;
  } > PSRAM

  /DISCARD/ : { *(.comment) *(.note*) }
}
