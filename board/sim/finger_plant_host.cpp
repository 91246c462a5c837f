#include "board/sim/finger_plant_host.hpp"

#include <stdexcept>
#include <string>

#include "board/sim/param_file.hpp"

namespace phalanx::sim {

PlantParams load_plant_file(const std::filesystem::path& path) { return read_param_file<PlantParams>(path); }

FingerPlant make_plant(const PlantParams& params) {
  std::optional<FingerPlant> plant = FingerPlant::create(params);
  if (!plant) {
    const Validation v = params.validate();
    throw std::invalid_argument("PlantParams: " + std::string(v.field) + ": " + std::string(v.reason));
  }
  return std::move(*plant);
}

}  // namespace phalanx::sim
