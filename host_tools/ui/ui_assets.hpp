#pragma once
// The page's files, embedded into the binary at build time (CMake turns
// host_tools/ui/web/ and uPlot from the npm lockfile into ui_assets.cpp):
// no file next to the binary, no fetch from the internet at run time.
#include <cstddef>
#include <string_view>

namespace phalanx::ui {

struct Asset {
  std::string_view path;  // "/app.js"
  std::string_view type;  // "text/javascript; charset=utf-8"
  std::string_view body;
};

/// The asset served at `path`, or nullptr.
[[nodiscard]] const Asset* find_asset(std::string_view path);

}  // namespace phalanx::ui
