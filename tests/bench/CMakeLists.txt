# Google Benchmark: run and reported by ctest (label "benchmark", left out of
# the sanitizer preset). The figures go into the issue notes.
add_executable(bench_finger bench_finger.cpp)
target_link_libraries(bench_finger PRIVATE phalanx_experiment benchmark::benchmark phalanx_warnings)
target_include_directories(bench_finger PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME bench_finger COMMAND bench_finger --benchmark_min_time=0.2 --benchmark_counters_tabular=true)
set_tests_properties(bench_finger PROPERTIES LABELS benchmark)
