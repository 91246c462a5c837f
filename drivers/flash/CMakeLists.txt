# drivers/flash: the flash device interface (all builds) and a RAM-backed
# emulation with power-cut injection (host builds only).
add_library(phalanx_flash INTERFACE)
add_library(phalanx::flash ALIAS phalanx_flash)
target_include_directories(phalanx_flash INTERFACE ${PROJECT_SOURCE_DIR})

if(NOT CMAKE_CROSSCOMPILING)
  add_library(phalanx_flash_emulated STATIC emulated_flash.cpp)
  add_library(phalanx::flash_emulated ALIAS phalanx_flash_emulated)
  target_link_libraries(phalanx_flash_emulated PUBLIC phalanx_flash PRIVATE phalanx_warnings)
endif()
