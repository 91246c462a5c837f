# drivers/adc: STM32G4 ADC1/ADC2 injected conversions triggered by a PWM timer.
add_library(phalanx_drivers_adc STATIC injected_adc.cpp)
add_library(phalanx::drivers_adc ALIAS phalanx_drivers_adc)
target_include_directories(phalanx_drivers_adc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_drivers_adc PRIVATE phalanx_warnings)
