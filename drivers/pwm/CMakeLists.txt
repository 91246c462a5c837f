# drivers/pwm: PwmOutput interface, advanced-timer (TIM1/8/20) three-phase PWM,
# timer register overlay shared with drivers/encoder and the board.
add_library(phalanx_drivers_pwm STATIC advanced_timer_pwm.cpp)
add_library(phalanx::drivers_pwm ALIAS phalanx_drivers_pwm)
target_include_directories(phalanx_drivers_pwm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_drivers_pwm PRIVATE phalanx_warnings)
