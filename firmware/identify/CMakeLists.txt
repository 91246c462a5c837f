# firmware/identify: the identification data collection (SPEC §2.2) as a
# state machine with a fixed RAM log. Header-only, hardware-free.
add_library(phalanx_firmware_identify INTERFACE)
add_library(phalanx::firmware_identify ALIAS phalanx_firmware_identify)
target_include_directories(phalanx_firmware_identify INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_firmware_identify INTERFACE phalanx::control)
