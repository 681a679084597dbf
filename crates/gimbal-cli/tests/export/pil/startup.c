/* Start-up code of the processor-in-the-loop test program (this project's own): the Cortex-M
 * vector table and the reset handler. The reset handler enables the FPU (CP10 and CP11 full
 * access in CPACR; without it the first floating-point instruction faults), copies .data from
 * flash, zeroes .bss, opens newlib's semihosting streams and ends the program (and QEMU, through
 * semihosting) with main's result. A fault ends it with status 3. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t pil_data_load[], pil_data_start[], pil_data_end[], pil_bss_start[], pil_bss_end[];
extern uint32_t pil_stack_top[];
extern int main(void);
extern void initialise_monitor_handles(void);

void pil_reset(void);
void pil_fault(void);

void pil_fault(void)
{
    exit(3);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))pil_stack_top, /* initial stack pointer */
    pil_reset,                     /* reset */
    pil_fault,                     /* NMI */
    pil_fault,                     /* HardFault */
    pil_fault,                     /* MemManage */
    pil_fault,                     /* BusFault */
    pil_fault,                     /* UsageFault */
    0, 0, 0, 0,
    pil_fault, /* SVCall */
    pil_fault, /* DebugMonitor */
    0,
    pil_fault, /* PendSV */
    pil_fault, /* SysTick */
};

void pil_reset(void)
{
    uint32_t *src = pil_data_load, *dst = pil_data_start;
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
    while (dst < pil_data_end) {
        *dst++ = *src++;
    }
    for (dst = pil_bss_start; dst < pil_bss_end;) {
        *dst++ = 0;
    }
    initialise_monitor_handles();
    exit(main());
}
