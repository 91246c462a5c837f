# Every tests/control/test_*.cpp is one unit-test executable against control/.
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS unit_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(control_${name} SOURCES ${src} LIBS phalanx::control LABELS unit)
endforeach()
