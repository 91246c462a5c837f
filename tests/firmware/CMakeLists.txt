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

# The host_sim board (board/host_sim). It belongs beside board/sim in the top
# CMakeLists.txt; added from here until it is (it must come after the
# sanitizer flags and the host packages are set up there).
if(NOT TARGET phalanx_host_sim)
  add_subdirectory(${PROJECT_SOURCE_DIR}/board/host_sim ${PROJECT_BINARY_DIR}/board/host_sim)
endif()
foreach(src IN LISTS app_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(firmware_${name} SOURCES ${src} LIBS phalanx_host_sim LABELS unit)
endforeach()
