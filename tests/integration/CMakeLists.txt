# Closed-loop tests: the controller (control/) against the simulated thumb
# (board/sim), through the experiment's runner (host_tools/experiment).
add_library(phalanx_test_support STATIC ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
target_include_directories(phalanx_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_test_support PRIVATE phalanx_warnings)

phalanx_add_test(integration_no_allocation SOURCES test_no_allocation.cpp
  LIBS phalanx_experiment phalanx_test_support LABELS integration)
phalanx_add_test(integration_closed_loop SOURCES test_closed_loop_requirements.cpp
  LIBS phalanx_experiment LABELS integration)
phalanx_add_test(integration_closed_loop_scenario SOURCES test_closed_loop_scenario.cpp
  LIBS phalanx_experiment LABELS integration)
# Issue 9: 20/45/70/75 deg flexion steps and the abduction sweep in Q16 through
# the reference rate limiter, alone and inside the finger application (its
# reference path): no observer clipping, the finger arrives.
phalanx_add_test(integration_large_moves SOURCES test_large_moves.cpp
  LIBS phalanx_experiment phalanx_host_sim LABELS integration)
# The same scenario's metrics on the emulated boards against this build's
# (tests/target/compare_scenario.sh): runs the images of the cross trees
# (build/qemu-m4: float on the M4, build/qemu-m3: Q16 on the M3); skipped
# when an image is not built (the cross trees are not rebuilt from here:
# build their presets first, or the images are stale). Tolerances (deg,
# absolute, per metric):
#  - Q16: 2e-9, i.e. equal to the printed digit: integer arithmetic on an
#    IEEE double plant; the ARM run must reproduce the host's exactly.
#  - float, rms_deg and cross_peak_deg (the transient): 0.002 deg (~1.5
#    encoder counts of 2 pi / 2^18). The runs differ by rounding only: GCC
#    contracts a*b+c into the M4's vfma (C++ defaults to -ffp-contract=fast;
#    x86-64 without -march has no FMA), and newlib vs glibc float libm.
#  - float, sse_deg and final_deg (where the finger comes to rest): 0.05 deg,
#    the steady-state requirement of the control-core issue. With stiction
#    above the Coulomb level the rest point anywhere inside the friction band
#    is a solution, and a last-bit difference can end the final stick-slip
#    a few counts earlier or later (seen: 0.02 deg on the abduction step).
set(PHALANX_QEMU_M4_DIR ${PROJECT_SOURCE_DIR}/build/qemu-m4 CACHE PATH "qemu-m4 cross build tree (scenario.compare)")
set(PHALANX_QEMU_M3_DIR ${PROJECT_SOURCE_DIR}/build/qemu-m3 CACHE PATH "qemu-m3 cross build tree (scenario.compare)")
find_program(PHALANX_QEMU_ARM qemu-system-arm)
if(NOT PHALANX_QEMU_ARM)
  set(PHALANX_QEMU_ARM qemu-system-arm)
endif()
foreach(board IN ITEMS "m4;mps2-an386;cortex-m4;${PHALANX_QEMU_M4_DIR}" "m3;mps2-an385;cortex-m3;${PHALANX_QEMU_M3_DIR}")
  list(GET board 0 name)
  list(GET board 1 machine)
  list(GET board 2 cpu)
  list(GET board 3 dir)
  add_test(NAME scenario.compare.qemu-${name}
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/target/compare_scenario.sh ${PHALANX_QEMU_ARM} ${machine} ${cpu}
            ${dir}/tests/target/test_closed_loop.elf 0.002 0.05 2e-9
            -- $<TARGET_FILE:integration_closed_loop_scenario> --gtest_filter=ClosedLoopScenario.*)
  set_tests_properties(scenario.compare.qemu-${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
    LABELS "integration;qemu;scenario")
endforeach()

# The application scenario (board/sim/app_scenario.hpp): the whole finger
# application against the plant, host_sim --scenario app-steps against
# tests/target/test_app_scenario.elf, float on the M4, Q16 on the M3, with
# the tolerances above (the same reasoning: the float runs differ by
# rounding only, the Q16 runs must be equal).
foreach(board IN ITEMS "m4;mps2-an386;cortex-m4;${PHALANX_QEMU_M4_DIR};float"
                       "m3;mps2-an385;cortex-m3;${PHALANX_QEMU_M3_DIR};q16")
  list(GET board 0 name)
  list(GET board 1 machine)
  list(GET board 2 cpu)
  list(GET board 3 dir)
  list(GET board 4 scalar)
  add_test(NAME scenario.compare.app.qemu-${name}
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/target/compare_scenario.sh ${PHALANX_QEMU_ARM} ${machine} ${cpu}
            ${dir}/tests/target/test_app_scenario.elf 0.002 0.05 2e-9
            -- $<TARGET_FILE:host_sim> --scenario app-steps --scalar ${scalar})
  set_tests_properties(scenario.compare.app.qemu-${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
    LABELS "integration;qemu;scenario")
endforeach()
# Issue 9: synchronisation under saturation, the FRS priority scheme against
# per-motor clipping on every direction, realistic drive on, float and Q16.
phalanx_add_test(integration_saturation_priority SOURCES test_saturation_priority.cpp
  LIBS phalanx_sim LABELS integration)
