/* The memories of QEMU's MPS2 boards (AN386: Cortex-M4, AN500: Cortex-M7): code in
   ZBT SSRAM1 at 0, data in SSRAM2/3 at 0x2000_0000 (4 MB; 256K is enough for every case
   here and keeps the stack painting short). A real chip's memory.x names its own flash and
   RAM, e.g. an STM32F405: FLASH 0x0800_0000, 1M; RAM 0x2000_0000, 128K. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 256K
}
