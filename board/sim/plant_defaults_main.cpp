// Prints the default plant parameter file (the thumb) to stdout, or writes it
// to the path given as the only argument.
#include <cstdio>
#include <exception>
#include <string>

#include "board/sim/finger_plant.hpp"
#include "board/sim/param_file.hpp"

namespace {
constexpr const char* kTitle = "phalanx simulated finger: the thumb of the thesis (generated from the defaults)";
}

int main(int argc, char** argv) {
  try {
    const phalanx::sim::PlantParams p = phalanx::sim::default_plant_params();
    if (argc == 2) {
      phalanx::sim::write_param_file(argv[1], p, kTitle);
    } else {
      const std::string s = phalanx::sim::write_param_string(p, kTitle);
      std::fwrite(s.data(), 1, s.size(), stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
