# Every tests/glove/test_*.cpp is one executable against phalanx_glove (the
# glove reader, simulated glove, recordings, calibration, teleoperation).
file(GLOB glove_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS glove_tests)
  get_filename_component(name ${src} NAME_WE)
  phalanx_add_test(glove_${name} SOURCES ${src} LIBS phalanx_glove LABELS unit)
  target_compile_definitions(glove_${name} PRIVATE PHALANX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# phalanx glove record / info on the simulated glove, and the main job's
# calibration chain (synth, calibrate --from, evaluate, teleop) (cli_glove.cmake).
if(TARGET phalanx)
  foreach(case IN ITEMS record info bad_input chain)
    add_test(NAME cli.glove.${case}
      COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx> -DSRC=${PROJECT_SOURCE_DIR}
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_glove_${case} -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_glove.cmake)
    set_tests_properties(cli.glove.${case} PROPERTIES LABELS "integration;cli" TIMEOUT 120)
  endforeach()
endif()

# The calibration's HandModel adapter (header-only) needs the URDF library.
if(TARGET glove_test_hand_model_kinematics)
  target_link_libraries(glove_test_hand_model_kinematics PRIVATE phalanx_hand)
endif()
