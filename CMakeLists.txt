cmake_minimum_required(VERSION 3.25)
project(phalanx VERSION 0.1.0 LANGUAGES C CXX)

# One tree, three kinds of build:
#  - host (default): control/, the simulated finger, host tools, all tests;
#  - cross (CMAKE_CROSSCOMPILING): control/ and the firmware images only.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # pch_defines,time_macros: what ccache needs to cache a translation unit
  # that uses a precompiled header (the phalanx CLI's, host_tools/).
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_SLOPPINESS=pch_defines,time_macros ${CCACHE_PROGRAM})
endif()

include(cmake/warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(NOT CMAKE_CROSSCOMPILING)
  # Before any target of ours: every host library is instrumented too.
  option(PHALANX_SANITIZE "Build with ASan+UBSan" OFF)
  # The fuzz tree (preset fuzz, clang): everything instrumented for libFuzzer
  # with ASan+UBSan; only the fuzz targets and what they need are built.
  option(PHALANX_FUZZ "Build the libFuzzer targets (tests/fuzz) instead of the tests" OFF)
  if(PHALANX_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
  elseif(PHALANX_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
  endif()
endif()

add_subdirectory(control)
add_subdirectory(drivers)
add_subdirectory(firmware)

if(NOT CMAKE_CROSSCOMPILING)

  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)

  enable_testing()
  if(PHALANX_FUZZ)
    add_subdirectory(board/sim EXCLUDE_FROM_ALL)
    add_subdirectory(board/host_sim EXCLUDE_FROM_ALL)
    add_subdirectory(board/sim_hand EXCLUDE_FROM_ALL)
    add_subdirectory(host_tools EXCLUDE_FROM_ALL)
    add_subdirectory(tests/fuzz)
  else()
    add_subdirectory(board/sim)
    add_subdirectory(board/host_sim)
    add_subdirectory(board/sim_hand)
    add_subdirectory(host_tools)
    add_subdirectory(tests)
  endif()
else()
  # Cross build: one board per build tree (PHALANX_BOARD, set by the preset),
  # one core (PHALANX_CPU, read by toolchain/arm-none-eabi.cmake).
  set(PHALANX_BOARD "qemu_m4" CACHE STRING "Board of this cross build: qemu_m4, qemu_m3 or finger_g474")
  set_property(CACHE PHALANX_BOARD PROPERTY STRINGS qemu_m4 qemu_m3 finger_g474)
  enable_testing()
  include(cmake/phalanx_target.cmake)
  # __FILE__ (fault and assert reports) relative to the tree: shorter images.
  add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)

  if(PHALANX_BOARD MATCHES "^qemu_")
    add_subdirectory(board/qemu_common)
    add_subdirectory(board/${PHALANX_BOARD})
    add_subdirectory(board/sim)  # the plant core only (plant in the loop)
    add_subdirectory(tests/target)
  elseif(PHALANX_BOARD STREQUAL "finger_g474")
    # Written by the board's engineer; until it exists this build is empty.
    if(EXISTS ${PROJECT_SOURCE_DIR}/board/finger_g474/CMakeLists.txt)
      add_subdirectory(board/finger_g474)
    else()
      message(WARNING "board/finger_g474 does not exist yet: the finger build has no image")
    endif()
  else()
    message(FATAL_ERROR "PHALANX_BOARD='${PHALANX_BOARD}' is not a board")
  endif()

  # Every executable of the build gets the link (no heap) and size checks.
  phalanx_check_all_images()
endif()
