# drivers/encoder: timer encoder mode (TIM2/3/4/5) + velocity estimator.
add_library(phalanx_drivers_encoder STATIC timer_encoder.cpp)
add_library(phalanx::drivers_encoder ALIAS phalanx_drivers_encoder)
target_include_directories(phalanx_drivers_encoder PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_drivers_encoder PRIVATE phalanx_warnings)
