/* Linker script for QEMU's mps2-an385 / mps2-an386 (same memory map):
 *   0x00000000  ZBT SSRAM1,   4 MiB: code and constants (our "flash"); the
 *               vector table sits at 0x0 (VTOR resets to 0)
 *   0x20000000  ZBT SSRAM2&3, 4 MiB: .data, .bss, the stack
 * (QEMU hw/arm/mps2.c; the 16 MiB PSRAM at 0x21000000 is not used.)
 * No heap: nothing defines `end` or a heap region, and no _sbrk is linked.
 * The stack size comes from __stack_size__ (-Wl,--defsym), default 8 KiB.
 */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(Reset_Handler)
__stack_size__ = DEFINED(__stack_size__) ? __stack_size__ : 8K;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > CODE

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > CODE

  /* Unwind tables of libgcc objects; our code is -fno-exceptions. */
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE

  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array*))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > CODE

  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT_BY_INIT_PRIORITY(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > CODE

  .data : ALIGN(4)
  {
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > CODE
  __data_load__ = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom__ = .;
    . += __stack_size__;
    . = ALIGN(8);
    __stack_top__ = .;
  } > RAM

  /* Static destructors never run on a bare-metal image. */
  /DISCARD/ : { *(.fini_array*) *(.fini) *(.init) }
}
