# The simulated finger (host only): the parameter-file binder and the plant.

# TOML/JSON binding of any visit_params Config.
add_library(phalanx_paramfile STATIC param_file.cpp)
target_include_directories(phalanx_paramfile PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_paramfile
  PUBLIC phalanx::control nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus phalanx_warnings)

# The finger plant: motors, differential, friction, stops, sensors.
add_library(phalanx_sim STATIC finger_plant.cpp)
target_include_directories(phalanx_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_sim
  PUBLIC phalanx::control phalanx_paramfile Eigen3::Eigen
  PRIVATE phalanx_warnings)

# Writes the default plant file (board/sim/thumb.toml is its output):
#   phalanx_plant_defaults > board/sim/thumb.toml
# (to be replaced by `phalanx plant --dump`).
add_executable(phalanx_plant_defaults plant_defaults_main.cpp)
target_link_libraries(phalanx_plant_defaults PRIVATE phalanx_sim phalanx_warnings)
