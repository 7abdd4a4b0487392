/* Arm MPS2 with the AN386 FPGA image (Cortex-M4), as QEMU's mps2-an386 models
   it: 4 MB of SSRAM1 at 0x00000000 for code and read-only data (the vector
   table first), 4 MB of SSRAM2/3 at 0x20000000 for data, bss, heap and stack. */
ENTRY(Reset_Handler)

MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 64K;

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text*)
    KEEP(*(.init))
    KEEP(*(.fini))
    *(.rodata*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    __fini_array_start = .;
    KEEP(*(.fini_array))
    __fini_array_end = .;
  } > CODE

  .ARM.exidx : { *(.ARM.exidx*) } > CODE

  __data_load = LOADADDR(.data);
  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* newlib's sbrk grows the heap from `end` (stdio's buffers; the core uses none). */
  . = ALIGN(8);
  end = .;
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __stack_top - STACK_SIZE;
  ASSERT(end <= __stack_limit, "static RAM and the stack overlap")
}
