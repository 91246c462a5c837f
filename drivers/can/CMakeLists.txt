# drivers/can: the CAN frame and interface (all builds), the STM32G4 FDCAN driver.
# SocketCAN and the simulated bus will add their own targets here.
add_library(phalanx_can_interface INTERFACE)
add_library(phalanx::can_interface ALIAS phalanx_can_interface)
target_include_directories(phalanx_can_interface INTERFACE ${PROJECT_SOURCE_DIR})

add_library(phalanx_drivers_fdcan STATIC fdcan.cpp)
add_library(phalanx::drivers_fdcan ALIAS phalanx_drivers_fdcan)
target_link_libraries(phalanx_drivers_fdcan PUBLIC phalanx_can_interface PRIVATE phalanx_warnings)
