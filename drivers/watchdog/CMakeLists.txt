# drivers/watchdog: STM32G4 IWDG (header-only template on the register block).
add_library(phalanx_drivers_watchdog INTERFACE)
add_library(phalanx::drivers_watchdog ALIAS phalanx_drivers_watchdog)
target_include_directories(phalanx_drivers_watchdog INTERFACE ${PROJECT_SOURCE_DIR})
