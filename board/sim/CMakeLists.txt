# The simulated finger.
#  phalanx_plant  the plant core (dynamics + sensors, finger_plant.*, and
#                 the parameter set with its defaults, plant_params.hpp):
#                 target-safe, also built by the cross builds (plant in the
#                 loop on the emulated boards);
#  phalanx_sim    (host) the core plus plant files and the throwing
#                 constructor (finger_plant_host.*);
#  phalanx_paramfile (host) TOML/JSON binding of any visit_params Config.

add_library(phalanx_plant STATIC finger_plant.cpp)
target_include_directories(phalanx_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_plant PUBLIC phalanx::control Eigen3::Eigen PRIVATE phalanx_warnings)

if(CMAKE_CROSSCOMPILING)
  return()
endif()

add_library(phalanx_paramfile STATIC param_file.cpp)
target_include_directories(phalanx_paramfile PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_paramfile
  PUBLIC phalanx::control nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus phalanx_warnings)

add_library(phalanx_sim STATIC finger_plant_host.cpp)
target_include_directories(phalanx_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_sim
  PUBLIC phalanx_plant phalanx::control phalanx_paramfile Eigen3::Eigen
  PRIVATE phalanx_warnings)

# Writes the default plant file (board/sim/thumb.toml is its output):
#   phalanx_plant_defaults > board/sim/thumb.toml
# (to be replaced by `phalanx plant --dump`).
add_executable(phalanx_plant_defaults plant_defaults_main.cpp)
target_link_libraries(phalanx_plant_defaults PRIVATE phalanx_sim phalanx_warnings)
