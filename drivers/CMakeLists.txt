# drivers/: device interfaces and their implementations. They know nothing
# of control/ or firmware/.
add_subdirectory(flash)
add_subdirectory(can)
add_subdirectory(pwm)
add_subdirectory(adc)
add_subdirectory(encoder)
add_subdirectory(watchdog)
