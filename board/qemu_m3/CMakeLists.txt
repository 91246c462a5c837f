# The emulated FPU-less board: QEMU mps2-an385 (Cortex-M3, 25 MHz), Q-format
# control code (float still builds, soft-float, for comparison). Build with
# the qemu-m3 preset.
if(NOT PHALANX_CPU STREQUAL "cortex-m3")
  message(FATAL_ERROR "board qemu_m3 needs PHALANX_CPU=cortex-m3 (got ${PHALANX_CPU})")
endif()
phalanx_qemu_board(MACHINE mps2-an385 CPU cortex-m3 SCALAR q16)
