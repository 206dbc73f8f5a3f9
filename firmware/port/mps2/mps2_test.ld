/* The QEMU mps2 boards (AN386, AN500) for the test images: code in ZBT SSRAM1 at 0x00000000,
   data in SSRAM2/3 at 0x20000000. The regions are the test images' budget (128 KiB flash, 32 KiB
   RAM of which 4 KiB stack), not the boards' 4 MiB: an image that outgrows them fails to link. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 128K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 32K
}
_stack_size = 4K;
INCLUDE mps2_sections.ld
