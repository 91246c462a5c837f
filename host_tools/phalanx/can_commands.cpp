#include "host_tools/phalanx/can_commands.hpp"

#include <cstdio>
#include <exception>

#include "board/sim_hand/hand_description.hpp"
#include "host_tools/bus/host_bus.hpp"
#include "host_tools/canopen/param_transfer.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "host_tools/phalanx/can_context.hpp"

namespace phalanx::cli {

struct CanCommands {
  std::vector<std::pair<CLI::App*, Runner>> commands;
};

std::shared_ptr<CanCommands> add_can_commands(CLI::App& app) {
  auto c = std::make_shared<CanCommands>();
  register_scan(app, c->commands);
  register_params(app, c->commands);
  register_monitor(app, c->commands);
  register_decode(app, c->commands);
  register_generated(app, c->commands);
  register_sdo(app, c->commands);
  register_nmt(app, c->commands);
  register_move(app, c->commands);
  register_identify(app, c->commands);
  register_sim_hand(app, c->commands);
  register_glove_io(app, c->commands);
  register_glove_calibration(app, c->commands);
  register_glove_teleop(app, c->commands);
  register_bridge(app, c->commands);
  register_ui(app, c->commands);
  return c;
}

std::optional<int> run_can_command(CanCommands& commands) {
  for (auto& [cmd, run] : commands.commands) {
    if (!cmd->parsed()) continue;
    try {
      return run();
    } catch (const BadInput& e) {
      std::fprintf(stderr, "phalanx: %s\n", e.what());
      return kExitBadInput;
    } catch (const board::sim_hand::HandDescriptionError& e) {
      std::fprintf(stderr, "phalanx: %s\n", e.what());
      return kExitBadInput;
    } catch (const host::BusError& e) {
      std::fprintf(stderr, "phalanx: bus error: %s\n", e.what());
      return kExitFailure;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "phalanx: %s\n", e.what());
      return kExitFailure;
    }
  }
  return std::nullopt;
}

}  // namespace phalanx::cli
