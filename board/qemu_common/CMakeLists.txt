# Bare-metal support shared by the emulated MPS2 boards (qemu_m4, qemu_m3):
# vector table and reset, fault reporting, semihosting console and exit,
# SysTick loop clock, icount-based instruction counter, linker script.

# phalanx_qemu_board(MACHINE <qemu machine> CPU <qemu cpu> SCALAR float|q16)
# Creates `phalanx_board`, the target every image of this build links, and
# the cache entries the QEMU test launcher reads.
function(phalanx_qemu_board)
  cmake_parse_arguments(ARG "" "MACHINE;CPU;SCALAR" "" ${ARGN})
  set(dir ${PROJECT_SOURCE_DIR}/board/qemu_common)
  # An OBJECT library, so that the vector table and the strong interrupt
  # handlers are always linked (an archive member nobody references would
  # be skipped); --gc-sections still drops what is unused.
  add_library(phalanx_board OBJECT
    ${dir}/startup.cpp ${dir}/semihost.cpp ${dir}/target_io.cpp ${dir}/loop_clock.cpp)
  target_include_directories(phalanx_board PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(phalanx_board PRIVATE phalanx_warnings)
  string(TOUPPER "${ARG_SCALAR}" scalar_upper)
  target_compile_definitions(phalanx_board PUBLIC
    PHALANX_BOARD_NAME="${PHALANX_BOARD}" PHALANX_SCALAR_${scalar_upper}=1 PHALANX_TARGET_QEMU=1)
  target_link_options(phalanx_board INTERFACE -T${dir}/mps2.ld)
  set_property(TARGET phalanx_board APPEND PROPERTY INTERFACE_LINK_DEPENDS ${dir}/mps2.ld)
  # The plant-in-the-loop application board (plant_board.hpp): the loop
  # (SysTick + PendSV) as a library of its own, so that only the images that
  # run the application get its PendSV handler.
  add_library(phalanx_qemu_app STATIC ${dir}/app_loop.cpp)
  target_include_directories(phalanx_qemu_app PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(phalanx_qemu_app PUBLIC phalanx_board phalanx_plant phalanx_firmware_app PRIVATE phalanx_warnings)
  set(PHALANX_QEMU_MACHINE ${ARG_MACHINE} CACHE INTERNAL "QEMU machine of this board")
  set(PHALANX_QEMU_CPU ${ARG_CPU} CACHE INTERNAL "QEMU CPU of this board")
  set(PHALANX_BOARD_SCALAR ${ARG_SCALAR} CACHE INTERNAL "scalar type the board's control code uses")
endfunction()
