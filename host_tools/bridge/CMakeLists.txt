# The DDS bridge (issue 12, host only): one hand's CAN bus on a DDS domain
# with ROS 2's wire conventions. The ROS 2 message types are IDL written by
# hand (idl/), compiled by CycloneDDS's idlc at build time into C types and
# topic descriptors (phalanx_ros_types); the bridge itself is C++
# (phalanx_bridge), used by `phalanx bridge` and the tests in tests/bridge/.
find_package(CycloneDDS REQUIRED)

set(phalanx_ros_idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/builtin_interfaces.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/std_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/sensor_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/trajectory_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/diagnostic_msgs.idl)
# idlc's target carries the generated files as INTERFACE sources, which would
# compile them into every target linking it: one static library of them
# instead, compiled without the project's warning set (it is idlc's code).
idlc_generate(TARGET phalanx_ros_idlc FILES ${phalanx_ros_idl}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
  DEFAULT_EXTENSIBILITY final)
set(phalanx_ros_generated "")
foreach(idl IN LISTS phalanx_ros_idl)
  get_filename_component(stem ${idl} NAME_WE)
  list(APPEND phalanx_ros_generated ${CMAKE_CURRENT_BINARY_DIR}/${stem}.c)
endforeach()
add_library(phalanx_ros_types STATIC ${phalanx_ros_generated})
add_dependencies(phalanx_ros_types phalanx_ros_idlc_generate)
# SYSTEM: idlc's identifiers (pkg_msg_dds__Type_) are its own; clang-tidy checks our code only.
target_include_directories(phalanx_ros_types SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(phalanx_ros_types PUBLIC CycloneDDS::ddsc)

# urdfdom: the joint names of the hand's URDF (--urdf).
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# The bridge's decisions and its wire (no bus): topics and QoS, the command
# gate, stream safety, trajectories, joint names.
add_library(phalanx_bridge_core STATIC topics.cpp command_gate.cpp trajectory_player.cpp joint_names.cpp
  teleop_station.cpp)
target_include_directories(phalanx_bridge_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_bridge_core PUBLIC phalanx_ros_types CycloneDDS::ddsc PkgConfig::URDFDOM phalanx_glove
  PRIVATE phalanx_warnings)
# The bridge on a bus: the CAN side and the loop.
add_library(phalanx_bridge STATIC hand_link.cpp dds_bridge.cpp)
target_include_directories(phalanx_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_bridge PUBLIC phalanx_bridge_core phalanx_host_lib PRIVATE phalanx_warnings)
