# Every tests/firmware/test_*.cpp is one unit-test executable against
# firmware/params and the emulated flash; the application's tests
# (test_app_*.cpp) link the host_sim board as well.
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER unit_tests EXCLUDE REGEX "/test_app_[^/]*\\.cpp$")
file(GLOB app_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_app_*.cpp)
find_package(Threads REQUIRED)
foreach(src IN LISTS unit_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(firmware_${name} SOURCES ${src}
    LIBS phalanx_firmware_params phalanx_flash_emulated Threads::Threads LABELS unit)
endforeach()

foreach(src IN LISTS app_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(firmware_${name} SOURCES ${src} LIBS phalanx_host_sim LABELS unit)
endforeach()
