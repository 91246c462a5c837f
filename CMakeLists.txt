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
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(control)

if(NOT CMAKE_CROSSCOMPILING)
  option(PHALANX_SANITIZE "Build with ASan+UBSan" OFF)
  if(PHALANX_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
  endif()

  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)

  enable_testing()
  add_subdirectory(board/sim)
  add_subdirectory(host_tools)
  add_subdirectory(tests)
endif()
