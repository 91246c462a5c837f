# Every tests/host/test_*.cpp is one executable against the host tools'
# libraries (SDO client, parameter files, candump logs, the simulated hand).
file(GLOB host_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS host_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(host_${name} SOURCES ${src} LIBS phalanx_host_lib LABELS unit)
  target_compile_definitions(host_${name} PRIVATE PHALANX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(host_test_node_no_allocation PRIVATE phalanx_test_support)

# The phalanx CAN commands end to end, as a user runs them (cli_can.cmake).
foreach(case IN ITEMS scan bad_files write_store_restore faults monitor_decode generated bus_gone global_options
                     foreign)
  add_test(NAME cli.can.${case}
    COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx> -DSRC=${PROJECT_SOURCE_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_can_${case} -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_can.cmake)
  set_tests_properties(cli.can.${case} PROPERTIES LABELS "integration;cli" TIMEOUT 300)
endforeach()

# phalanx identify end to end: frame loss and the flash, identified-then-run,
# re-fit and the second plant side by side (cli_identify.cmake).
foreach(case IN ITEMS flash_under_frame_loss then_run refit_compare)
  add_test(NAME cli.identify.${case}
    COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx> -DSRC=${PROJECT_SOURCE_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_identify_${case} -DCASE=${case}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_identify.cmake)
  set_tests_properties(cli.identify.${case} PROPERTIES LABELS "integration;cli" TIMEOUT 300)
endforeach()

# phalanx sdo / nmt / move end to end (cli_tool.cmake).
foreach(case IN ITEMS sdo nmt move)
  add_test(NAME cli.tool.${case}
    COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx> -DSRC=${PROJECT_SOURCE_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_tool_${case} -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_tool.cmake)
  set_tests_properties(cli.tool.${case} PROPERTIES LABELS "integration;cli" TIMEOUT 300)
endforeach()
