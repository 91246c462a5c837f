# The emulated finger board with an FPU: QEMU mps2-an386 (Cortex-M4F,
# 25 MHz), float control code. Build with the qemu-m4 preset.
if(NOT PHALANX_CPU STREQUAL "cortex-m4f")
  message(FATAL_ERROR "board qemu_m4 needs PHALANX_CPU=cortex-m4f (got ${PHALANX_CPU})")
endif()
phalanx_qemu_board(MACHINE mps2-an386 CPU cortex-m4 SCALAR float)
