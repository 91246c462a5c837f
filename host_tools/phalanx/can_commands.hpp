#pragma once
// The CAN commands of `phalanx`: scan, params, monitor, decode, and the
// generated artefacts (eds, dbc, budget). add_can_commands() registers them
// on the CLI; run_can_command() runs the one that was parsed.
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#pragma GCC diagnostic ignored "-Wnull-dereference"  // CLI11 2.1 with GCC 12, see main.cpp
#include <CLI/CLI.hpp>

namespace phalanx::cli {

struct CanCommands;

[[nodiscard]] std::shared_ptr<CanCommands> add_can_commands(CLI::App& app);
/// The exit code of the CAN command that was parsed, or nullopt if none was.
[[nodiscard]] std::optional<int> run_can_command(CanCommands& commands);

// One registration per file (cmd_*.cpp); each returns the runner of its
// command, called only when that command was parsed.
using Runner = std::function<int()>;
void register_scan(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_params(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_monitor(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_decode(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_generated(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_sdo(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_nmt(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_move(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_identify(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_sim_hand(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
// `phalanx glove ...` (cmd_glove_*.cpp share the parent, glove_command()) and `phalanx bridge`.
void register_glove_io(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_glove_calibration(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_glove_teleop(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
void register_bridge(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);
// `phalanx ui`: the web dashboard (host_tools/ui).
void register_ui(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out);

/// The `glove` subcommand, created by whichever glove registration runs first.
[[nodiscard]] CLI::App* glove_command(CLI::App& app);

}  // namespace phalanx::cli
