# The DDS bridge (issue 12): the wire (types, topics, QoS, CDR bytes), the
# bridge's decisions, and the scenarios with processes on two network
# namespaces (or loopback), a command stream that is killed, packet loss,
# latency and four bridges on one domain.
if(NOT TARGET phalanx_bridge_core)
  return()
endif()
phalanx_add_test(test_bridge_wire SOURCES test_bridge_wire.cpp LIBS phalanx_bridge_core LABELS bridge)
phalanx_add_test(test_bridge_logic SOURCES test_bridge_logic.cpp LIBS phalanx_bridge_core LABELS bridge)
# The glove station on DDS and the slow SDO values, in process on the
# simulated hand paced to the clock (domain 71; ~2 s each).
phalanx_add_test(test_bridge_teleop SOURCES test_bridge_teleop.cpp LIBS phalanx_bridge LABELS bridge)

# The station of the scenarios: a command publisher, a subscriber, the bus-log checks.
add_executable(bridge_peer bridge_peer.cpp)
target_link_libraries(bridge_peer PRIVATE phalanx_bridge phalanx_warnings)
target_include_directories(bridge_peer PRIVATE ${PROJECT_SOURCE_DIR})

# Each scenario runs real processes paced to the clock (bridge + simulated
# hand, the station), each on a DDS domain of its own (61..65): two_hosts
# ~8 s, loopback ~8 s, loss ~8 s, glove_dds (the glove station on the other
# host) ~5 s; measure is the gated measurement (four bridges, 10 000
# samples: 14 s here, budget 60 s).
set(bridge_scenario_dir ${CMAKE_CURRENT_BINARY_DIR}/scenarios)
foreach(scenario IN ITEMS two_hosts loss measure glove_dds)
  add_test(NAME bridge.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${scenario}.sh $<TARGET_FILE:phalanx> $<TARGET_FILE:bridge_peer>
            ${bridge_scenario_dir}/${scenario})
endforeach()
add_test(NAME bridge.two_hosts_loopback
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_hosts.sh $<TARGET_FILE:phalanx> $<TARGET_FILE:bridge_peer>
          ${bridge_scenario_dir}/two_hosts_loopback loopback)
set_tests_properties(bridge.two_hosts bridge.two_hosts_loopback bridge.loss bridge.glove_dds PROPERTIES
  LABELS bridge TIMEOUT 90 RESOURCE_LOCK bridge_dds)
# Loss: 1000 of 1000 commands on the bus in order since the stations' writers
# block up to 1 s instead of 100 ms at a full history (topics.hpp,
# kStationMaxBlocking; with 100 ms 13 of 1000 were dropped by dds_write) and
# the station's writer history holds the whole run (loss.sh: one command of
# 1000 was still dropped on CI's loaded machine with the 30 kB default).
set_tests_properties(bridge.measure PROPERTIES LABELS "bridge;measure" TIMEOUT 60 RESOURCE_LOCK bridge_dds)

# Benchmarks (label "benchmark", as tests/bench): the cost per finger sample
# and the heap allocations on the hot path, the bridge's and CycloneDDS's apart.
# Not in the sanitizer tree, which does not run them (tests/CMakeLists.txt).
if(NOT PHALANX_SANITIZE)
  add_executable(bench_bridge bench_bridge.cpp ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
  target_link_libraries(bench_bridge PRIVATE phalanx_bridge benchmark::benchmark phalanx_warnings)
  target_include_directories(bench_bridge PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME bench_bridge COMMAND bench_bridge --benchmark_min_time=0.2 --benchmark_counters_tabular=true)
  set_tests_properties(bench_bridge PROPERTIES LABELS benchmark)
endif()
