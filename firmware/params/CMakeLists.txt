# firmware/params: parameter images (CRC-32, schema), the A/B flash store and
# the staging/active hand-over to the loop. Header-only, hardware-free: builds
# for host and target alike.
add_library(phalanx_firmware_params INTERFACE)
add_library(phalanx::firmware_params ALIAS phalanx_firmware_params)
target_include_directories(phalanx_firmware_params INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_firmware_params INTERFACE phalanx::control phalanx_flash)
