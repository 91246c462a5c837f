# Host tools: the `phalanx` CLI and the libraries behind it (host only).
find_package(Threads REQUIRED)

# The SPEC §5 experiment: run specs, metrics, findings, report, orchestration,
# and (when the simulated finger is built) the closed-loop runner.
add_library(phalanx_experiment STATIC
  experiment/run_spec.cpp
  experiment/metrics.cpp
  experiment/findings.cpp
  experiment/report.cpp
  experiment/pd_fc_tuning.cpp
  experiment/admittance_study.cpp
  experiment/experiment.cpp)
target_include_directories(phalanx_experiment PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_experiment
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen phalanx::control Threads::Threads
  PRIVATE phalanx_warnings)
if(TARGET phalanx_sim AND TARGET phalanx_paramfile
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/experiment/closed_loop.cpp)
  target_sources(phalanx_experiment PRIVATE experiment/closed_loop.cpp
    experiment/plant_family.cpp experiment/family.cpp)  # the family of fingers (issue 9)
  target_link_libraries(phalanx_experiment PUBLIC phalanx_sim phalanx_paramfile)
  target_compile_definitions(phalanx_experiment PUBLIC PHALANX_HAVE_SIM=1)
endif()

# The data glove (issue 11, host only): the CyberGlove protocol, serial port,
# reader, simulated glove on a pseudo-terminal, recordings; calibration and
# teleoperation add their files to host_tools/glove/ too.
file(GLOB phalanx_glove_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/glove/*.cpp)
add_library(phalanx_glove STATIC ${phalanx_glove_sources})
target_include_directories(phalanx_glove PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_glove PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads
  PRIVATE phalanx_warnings)

# The robot hand's URDF and kinematics (issue 11, host only): urdfdom reads
# board/sim_hand/hand.urdf, which is also compiled in as the shipped default
# (re-configured when the file changes); own Eigen code for fingertips and
# Jacobians; the firmware's geometry and joint limits filled from it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
set(phalanx_hand_urdf ${PROJECT_SOURCE_DIR}/board/sim_hand/hand.urdf)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${phalanx_hand_urdf})
file(READ ${phalanx_hand_urdf} PHALANX_HAND_URDF_TEXT)
configure_file(hand/shipped_urdf.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/hand/shipped_urdf.cpp @ONLY)
file(GLOB phalanx_hand_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hand/*.cpp)
add_library(phalanx_hand STATIC ${phalanx_hand_sources} ${CMAKE_CURRENT_BINARY_DIR}/hand/shipped_urdf.cpp)
target_include_directories(phalanx_hand PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_hand PUBLIC Eigen3::Eigen phalanx::control PRIVATE PkgConfig::URDFDOM phalanx_warnings)

# The command-line tool: build/<preset>/host_tools/phalanx
file(GLOB phalanx_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phalanx/*.cpp)
add_executable(phalanx ${phalanx_cli_sources})
set_target_properties(phalanx PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(phalanx PRIVATE phalanx_experiment phalanx_host_lib CLI11::CLI11 phalanx_warnings)
target_link_libraries(phalanx PRIVATE phalanx_glove)
target_link_libraries(phalanx PRIVATE phalanx_hand)
# The CLI's common headers, compiled once per build tree (cli_pch.hpp says
# what they cost); ccache caches it with the sloppiness set at the top.
target_precompile_headers(phalanx PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/phalanx/cli_pch.hpp)
# CLI11 2.1's string splitting trips GCC 12's -Wnull-dereference (a false
# positive inside libstdc++'s basic_string once inlined). The files silenced
# it with a pragma before including CLI11; GCC does not keep a pragma's
# state in a precompiled header, so it is off for this target's files (a
# source property: it must follow phalanx_warnings' -Wnull-dereference).
set_source_files_properties(${phalanx_cli_sources} PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The CAN side of the tool, one library (host only):
#   bus/      the host's view of a bus: SocketCAN or the simulated hand
#   canopen/  SDO client, NMT master, scan, parameter transfers, EDS and DBC writers
#   params/   parameter-set files (TOML/JSON with units, schema, finger), diff
#   canlog/   candump log files, decoding them into telemetry and SDO traffic
#   identify/ friction identification: the log of 0x2103, the fits (Eigen), the report
file(GLOB phalanx_host_lib_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/bus/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/canopen/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/params/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/canlog/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/*.cpp)
add_library(phalanx_host_lib STATIC ${phalanx_host_lib_sources})
# libinih: the INI syntax of EDS files (canopen/eds_reader.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
target_include_directories(phalanx_host_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_host_lib
  PUBLIC phalanx_firmware_canopen phalanx_can_interface phalanx_paramfile nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus PkgConfig::INIH phalanx_warnings)
foreach(optional_lib IN ITEMS phalanx_can_sim phalanx_socketcan phalanx_sim_hand)
  if(TARGET ${optional_lib})
    target_link_libraries(phalanx_host_lib PUBLIC ${optional_lib})
  endif()
endforeach()

# The DDS bridge (issue 12): `phalanx bridge`, ROS 2 types from hand-written IDL.
add_subdirectory(bridge)
target_link_libraries(phalanx PRIVATE phalanx_bridge)

# Teleoperation (glove/teleop_*.cpp) drives the fingers over a HostBus.
target_link_libraries(phalanx_glove PUBLIC phalanx_host_lib)

# The web dashboard (issue 13): civetweb (HTTP + WebSocket), the page with
# uPlot bundled from npm's lockfile at build time, embedded into the binary.
add_subdirectory(ui)
target_link_libraries(phalanx PRIVATE phalanx_ui)
