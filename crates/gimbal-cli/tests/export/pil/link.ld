/* Linker script of the processor-in-the-loop test program (this project's own): QEMU's mps2-an386
 * board, a Cortex-M4F with 4 MiB of code memory at 0x00000000 and 4 MiB of data memory at
 * 0x20000000. Code, constants and the initial values of .data in FLASH; .data, .bss, the heap
 * and the stack (at the top, growing down) in RAM. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(pil_reset)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text*)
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
        KEEP(*(.init))
        KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    .data :
    {
        . = ALIGN(4);
        pil_data_start = .;
        *(.data*)
        . = ALIGN(4);
        pil_data_end = .;
    } > RAM AT > FLASH
    pil_data_load = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        pil_bss_start = .;
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        pil_bss_end = .;
        __bss_end__ = .;
    } > RAM

    /* the heap (newlib's sbrk) from here up, the stack from the top of RAM down */
    . = ALIGN(8);
    end = .;
    _end = .;
    __end__ = .;
    pil_stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack = pil_stack_top;
    __HeapLimit = pil_stack_top - 0x10000;
}
