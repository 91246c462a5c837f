# The SPEC §5 experiment around the closed-loop runner: specs, metrics,
# findings, report and orchestration (with a fake runner).
phalanx_add_test(experiment_run_spec SOURCES test_run_spec.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_metrics SOURCES test_metrics.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_findings SOURCES test_findings.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_orchestration SOURCES test_experiment.cpp LIBS phalanx_experiment LABELS unit)
if(TARGET phalanx_sim)
  # The family of fingers (issue 9): the generator and the judging, on made-up metrics.
  phalanx_add_test(experiment_plant_family SOURCES test_plant_family.cpp LIBS phalanx_experiment LABELS unit)
  # Admittance in closed loop (issue 9): the criteria on made-up traces and three stiffnesses on the default finger.
  phalanx_add_test(experiment_admittance SOURCES test_admittance_study.cpp LIBS phalanx_experiment LABELS sim)
endif()

# The CLI: a bad plant file is refused (exit 2, file/key/reason named, nothing
# run), bad names are refused, and a small real run works end to end.
if(TARGET phalanx)
  foreach(case wrong_unit missing_key out_of_range syntax)
    add_test(NAME experiment_cli_bad_plant_${case}
             COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx>
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_bad_plant_${case} -DCASE=${case}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_plant.cmake)
    set_tests_properties(experiment_cli_bad_plant_${case} PROPERTIES LABELS unit)
    add_test(NAME experiment_cli_bad_controller_${case}
             COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx>
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_bad_controller_${case} -DCASE=${case} -DKIND=controller
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_plant.cmake)
    set_tests_properties(experiment_cli_bad_controller_${case} PROPERTIES LABELS unit)
  endforeach()
  # Issue 9: a controller file whose derived Q16 constants do not fit; the family's refusals.
  add_test(NAME experiment_cli_bad_controller_q16
           COMMAND ${CMAKE_COMMAND} -DPHALANX=$<TARGET_FILE:phalanx>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_bad_controller_q16 -DCASE=q16 -DKIND=controller
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_plant.cmake)
  set_tests_properties(experiment_cli_bad_controller_q16 PROPERTIES LABELS unit)
  add_test(NAME experiment_cli_family_bad_tune
           COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=2 "-DEXPECT_REGEX=--tune must be truth or identified, not 'guess'"
                   -P ${PROJECT_SOURCE_DIR}/cmake/run_expect.cmake --
                   $<TARGET_FILE:phalanx> experiment --plants 2 --tune guess
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cli_family_bad_tune)
  set_tests_properties(experiment_cli_family_bad_tune PROPERTIES LABELS unit)
  # --tune identified end to end on one plant: the family runs `phalanx identify`
  # on it and loads the identified set (one finger: DIR/id/controller.toml);
  # 48 runs means the set was loaded and the acceptance set ran.
  add_test(NAME experiment_cli_family_identified
           COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=0 "-DEXPECT_REGEX=of 1 plants pass [^\n]*; 48 runs in"
                   -P ${PROJECT_SOURCE_DIR}/cmake/run_expect.cmake --
                   $<TARGET_FILE:phalanx> experiment --plants 1 --seed 1 --tune identified --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cli_family_identified)
  set_tests_properties(experiment_cli_family_identified PROPERTIES LABELS unit)
  add_test(NAME experiment_cli_bad_name
           COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=2 "-DEXPECT_REGEX=unknown direction 'x'"
                   -P ${PROJECT_SOURCE_DIR}/cmake/run_expect.cmake --
                   $<TARGET_FILE:phalanx> experiment --directions a,x --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_name)
  set_tests_properties(experiment_cli_bad_name PROPERTIES LABELS unit)
  add_test(NAME experiment_cli_small_run
           COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=0 "-DEXPECT_REGEX=wrote .*results.json"
                   -P ${PROJECT_SOURCE_DIR}/cmake/run_expect.cmake --
                   $<TARGET_FILE:phalanx> experiment --controllers pd,frs_fc --directions a,g --references step
                   --scalars float --no-sweep --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/cli_small_run)
  set_tests_properties(experiment_cli_small_run PROPERTIES LABELS sim)
endif()
