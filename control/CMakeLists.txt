# control/: pure math, header-only templates on the scalar type. It builds for
# the host and for every target; it includes nothing of ours but control/.
add_library(phalanx_control INTERFACE)
add_library(phalanx::control ALIAS phalanx_control)
target_include_directories(phalanx_control INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_control INTERFACE Eigen3::Eigen)
