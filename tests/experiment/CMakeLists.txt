# The SPEC §5 experiment around the closed-loop runner: specs, metrics,
# findings, report and orchestration (with a fake runner).
phalanx_add_test(experiment_run_spec SOURCES test_run_spec.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_metrics SOURCES test_metrics.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_findings SOURCES test_findings.cpp LIBS phalanx_experiment LABELS unit)
phalanx_add_test(experiment_orchestration SOURCES test_experiment.cpp LIBS phalanx_experiment LABELS unit)
