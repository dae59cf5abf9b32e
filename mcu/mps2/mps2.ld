/* The firmware's memory on QEMU's mps2-an386 (Cortex-M4) and mps2-an500 (Cortex-M7): code in
   ZBT SSRAM1 at 0, data and stack in ZBT SSRAM 2&3 at 0x20000000 (4 MiB each in QEMU). There is
   no heap: no section for one, and no _sbrk, so a call to malloc does not link. */
ENTRY(reset_handler)
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}
SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE
  . = ALIGN(4);
  __data_load = .;
  .data : AT(__data_load) {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM
  .bss (NOLOAD) : {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_bottom = .;
    . += 16K;
    __stack_top = .;
  } > RAM
}
