include(GoogleTest)

# phalanx_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...])
# One executable per unit; every gtest case becomes its own ctest test.
function(phalanx_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main phalanx_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(control)
add_subdirectory(firmware)
add_subdirectory(sim)
add_subdirectory(experiment)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(drivers)
