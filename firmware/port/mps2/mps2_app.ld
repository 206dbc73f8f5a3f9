/* The firmware image's budget on the mps2 boards (and on the MCU a robot carries): 96 KiB of
   flash, 16 KiB of static RAM and a 2 KiB stack. An image that outgrows it fails to link. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 96K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 18K
}
_stack_size = 2K;
INCLUDE mps2_sections.ld
