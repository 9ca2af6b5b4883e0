/* QEMU's mps2-an386 (Cortex-M4F): code memory (ZBT SSRAM1) at 0, data RAM at 0x20000000.
   The image sets its own limits below the board's 4 MB each: the sizes it reports are
   its own (arm-none-eabi-size). No heap: nothing here provides one. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 2048;
ENTRY(reset_handler)

SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(.init_array .init_array.*))
    __init_array_end = .;
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH
  /* Recorded test inputs (observations, transitions): not part of a controller. */
  .recorded : { . = ALIGN(4); KEEP(*(.recorded)) } > FLASH

  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*) *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : {
    . = ALIGN(8);
    __stack_bottom = .;
    . += STACK_SIZE;
    __stack_top = .;
  } > RAM
}
