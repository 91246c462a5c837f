# firmware/app: the board-agnostic finger application (loop, modes, commands,
# safety). Header-only, hardware-free: builds for host and target alike.
add_library(phalanx_firmware_app INTERFACE)
add_library(phalanx::firmware_app ALIAS phalanx_firmware_app)
target_include_directories(phalanx_firmware_app INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_firmware_app INTERFACE phalanx_firmware_params phalanx_firmware_identify phalanx::control)
