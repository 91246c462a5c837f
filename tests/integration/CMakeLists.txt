# Closed-loop tests: the controller (control/) against the simulated thumb
# (board/sim), through the experiment's runner (host_tools/experiment).
add_library(phalanx_test_support STATIC ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
target_include_directories(phalanx_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_test_support PRIVATE phalanx_warnings)

phalanx_add_test(integration_no_allocation SOURCES test_no_allocation.cpp
  LIBS phalanx_experiment phalanx_test_support LABELS integration)
phalanx_add_test(integration_closed_loop SOURCES test_closed_loop_requirements.cpp
  LIBS phalanx_experiment LABELS integration)
