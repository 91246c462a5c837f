# CMake toolchain file for Debian's arm-none-eabi-gcc (gcc-arm-none-eabi 12.2,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib).
#
#   cmake -DCMAKE_TOOLCHAIN_FILE=toolchain/arm-none-eabi.cmake -DPHALANX_CPU=cortex-m4f ...
#
# PHALANX_CPU selects the core (one core per build tree):
#   cortex-m4f  -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
#   cortex-m3   -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
#
# C library: newlib-nano (--specs=nano.specs), not picolibc. Debian 12 does
# ship picolibc-arm-none-eabi (1.8, installable from bookworm/main), but:
#  - newlib-nano comes with the packages we already depend on (the C++
#    library, libstdc++-arm-none-eabi-newlib, is built against newlib; there
#    is no picolibc build of libstdc++ in Debian 12, so a C++ image on
#    picolibc would mix two C libraries' headers);
#  - we use almost nothing of the C library: no stdio, no malloc, no
#    syscalls. What we take is libm (sqrtf, expf, tanhf ...), memcpy/memset,
#    and libgcc's soft-float on the M3. For that, newlib-nano and picolibc
#    are equivalent, and one less package is one less thing to break.
# We pass -nostartfiles (our own reset handler in board/) and link NO syscall
# stubs (no _sbrk, _write, _exit ...): anything that would pull in malloc,
# printf or abort fails to link instead of silently growing a heap.
#
# Eigen: toolchain/target_config.h is force-included into every C++ unit; it
# defines EIGEN_NO_MALLOC, EIGEN_NO_DEBUG and eigen_assert(x) -> a project
# trap, because Eigen's default assert is <cassert>'s, whose newlib
# implementation prints with fiprintf and so pulls in malloc.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_CROSSCOMPILING ON)

set(PHALANX_CPU "cortex-m4f" CACHE STRING "Target core: cortex-m4f or cortex-m3")
set_property(CACHE PHALANX_CPU PROPERTY STRINGS cortex-m4f cortex-m3)
# try_compile projects re-read this file: hand them the choice.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PHALANX_CPU)

set(_triple arm-none-eabi)
find_program(CMAKE_C_COMPILER ${_triple}-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER ${_triple}-g++ REQUIRED)
find_program(CMAKE_ASM_COMPILER ${_triple}-gcc REQUIRED)
find_program(CMAKE_OBJCOPY ${_triple}-objcopy REQUIRED)
find_program(CMAKE_SIZE ${_triple}-size REQUIRED)
find_program(CMAKE_NM ${_triple}-nm REQUIRED)
find_program(CMAKE_AR ${_triple}-ar REQUIRED)
find_program(CMAKE_RANLIB ${_triple}-ranlib REQUIRED)

if(PHALANX_CPU STREQUAL "cortex-m4f")
  set(_cpu_flags "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
elseif(PHALANX_CPU STREQUAL "cortex-m3")
  set(_cpu_flags "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
else()
  message(FATAL_ERROR "PHALANX_CPU='${PHALANX_CPU}': expected cortex-m4f or cortex-m3")
endif()

# -fno-math-errno: sqrtf becomes vsqrt.f32 on the FPU instead of a libm call
# that sets errno; results for valid inputs are the same bits.
set(_common "${_cpu_flags} -ffunction-sections -fdata-sections -fno-math-errno")
set(_cxx_only "-fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(_cxx_only "${_cxx_only} -include ${CMAKE_CURRENT_LIST_DIR}/target_config.h")

set(CMAKE_C_FLAGS_INIT "${_common}")
set(CMAKE_CXX_FLAGS_INIT "${_common} ${_cxx_only}")
set(CMAKE_ASM_FLAGS_INIT "${_cpu_flags}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_cpu_flags} --specs=nano.specs -nostartfiles -Wl,--gc-sections")
# Every image gets a map file beside it: <image>.elf.map.
foreach(_lang C CXX)
  set(CMAKE_${_lang}_LINK_EXECUTABLE
    "<CMAKE_${_lang}_COMPILER> <FLAGS> <CMAKE_${_lang}_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> -Wl,-Map=<TARGET>.map <LINK_LIBRARIES>")
endforeach()

# The compiler checks link a test program: there is no startup code or
# linker script yet at that point, so let them build a static library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Headers and libraries from the host must not leak in; programs run on the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Packages: BOTH, for Eigen3Config.cmake in /usr/share/eigen3 (header-only;
# its include dir is /usr/include/eigen3, which holds Eigen and nothing else).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
