#pragma once
// Host-only conveniences around the simulated finger (board/sim/finger_plant.hpp):
// plant files (TOML/JSON, board/sim/param_file.hpp) and a constructor that
// throws. The target builds use FingerPlant::create() and default_plant_params().
#include <filesystem>

#include "board/sim/finger_plant.hpp"

namespace phalanx::sim {

/// Loads a plant file (board/sim/param_file.hpp rules); throws ParamFileError.
[[nodiscard]] PlantParams load_plant_file(const std::filesystem::path& path);

/// FingerPlant::create() for host code that reports errors by exception:
/// throws std::invalid_argument("PlantParams: <field>: <reason>") for a bad set.
[[nodiscard]] FingerPlant make_plant(const PlantParams& params);

}  // namespace phalanx::sim
