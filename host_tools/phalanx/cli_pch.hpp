#pragma once
// Precompiled once for the phalanx CLI's translation units
// (host_tools/CMakeLists.txt, target_precompile_headers): the headers that
// nearly every command's file pulls in. CLI11 2.1 is header-only and costs
// ~7.7 s per translation unit on its own, nlohmann/json ~2.6 s and Eigen
// ~1.6 s, over 20 files and two host builds (host, host-asan).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>
