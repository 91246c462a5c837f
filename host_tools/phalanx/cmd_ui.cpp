// phalanx ui: the web dashboard (issue 13). The hand's bus in one thread
// (host_tools/ui/hand_session.hpp), the page and its WebSockets from
// civetweb's (host_tools/ui/ui_server.hpp). Binds 127.0.0.1 unless
// --listen says otherwise; prints the URL with this run's token; runs
// until Ctrl-C (or --duration), then idles every finger it drove.
#include <malloc.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>
#include <utility>

#include "host_tools/phalanx/can_commands.hpp"
#include "host_tools/phalanx/can_context.hpp"
#include "host_tools/phalanx/param_option.hpp"
#include "host_tools/ui/hand_session.hpp"
#include "host_tools/ui/ui_params.hpp"
#include "host_tools/ui/ui_security.hpp"
#include "host_tools/ui/ui_server.hpp"

namespace phalanx::cli {

namespace {

std::atomic<bool> g_ui_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
extern "C" void on_ui_stop_signal(int /*signal*/) { g_ui_stop.store(true); }

/// civetweb 1.15 reads a whole WebSocket frame into one malloc'd buffer before
/// the data handler can refuse it (no option or hook sees the length first),
/// so a client may make each worker thread allocate a frame of up to 2 GB.
/// glibc then raises its mmap threshold to the freed size (up to 32 MB) and
/// keeps later frames in each thread's arena: measured +10 MB of RSS kept per
/// 10 MB frame, 12 -> 178 MB after 20 of them. Held at glibc's starting value
/// (128 KiB) the threshold stops adapting: a large frame is mapped and given
/// back when it is freed.
void keep_large_buffers_unmapped() {
  constexpr int kMmapThreshold = 128 * 1024;
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) != 1) {
    std::fprintf(stderr, "phalanx ui: mallopt(M_MMAP_THRESHOLD) failed: large WebSocket frames may stay resident\n");
  }
}

struct UiArgs {
  CanOptions can;
  int port = 8787;
  std::string listen = "127.0.0.1";
  std::vector<std::string> params;
  double duration_s = 0.0;
  std::string url_file;
  bool list_params = false;
};

int run_ui(UiArgs a) {
  ui::UiParams p;
  for (const std::string& item : a.params) apply_param_option(p, item, "ui");
  if (a.list_params) {
    auto print = [](const control::ParamMeta& m, const float& v) {
      std::printf("%-20s %10.4f %-2s [%g, %g]  %s\n", std::string(m.name).c_str(), static_cast<double>(v),
                  std::string(m.unit).c_str(), static_cast<double>(m.min), static_cast<double>(m.max),
                  std::string(m.help).c_str());
    };
    ui::UiParams::visit_params(std::as_const(p), print);
    return kExitOk;
  }
  if (const control::Validation v = p.validate(); !v.ok()) {
    throw BadInput("--param " + std::string(v.field) + ": " + std::string(v.reason));
  }
  keep_large_buffers_unmapped();
  a.can.realtime = true;  // the simulated hand at the wall clock's pace: a person watches it
  CanSession s(a.can);
  ui::HandSession session(s.bus(), s.hand(), p);
  // Listen first: an address that cannot be bound refuses the command before
  // anything is sent to the fingers.
  ui::ServerOptions so;
  so.listen = a.listen;
  so.port = static_cast<std::uint16_t>(a.port);
  std::unique_ptr<ui::UiServer> server;
  try {
    server = std::make_unique<ui::UiServer>(session, p, so, ui::make_token());
  } catch (const std::exception& e) {
    throw BadInput(std::string("ui: ") + e.what() + "; nothing was sent");
  }
  try {
    session.prepare_and_start();
  } catch (const std::exception& e) {
    throw BadInput(std::string("ui: ") + e.what() + "; nothing was sent");
  }
  session.set_log([&server](const std::string& level, const std::string& text) { server->broadcast_log(level, text); });
  std::printf("phalanx ui: %zu fingers on %s\n", session.finger_count(), s.bus().name().c_str());
  if (a.listen != "127.0.0.1") {
    std::printf("phalanx ui: WARNING: listening on %s: other machines can reach this page\n", a.listen.c_str());
  }
  std::printf("phalanx ui: open %s\n", server->url().c_str());
  std::fflush(stdout);
  if (!a.url_file.empty()) {
    std::FILE* f = std::fopen(a.url_file.c_str(), "w");
    if (f == nullptr) throw BadInput("--url-file " + a.url_file + ": cannot be written");
    std::fprintf(f, "%s\n", server->url().c_str());
    std::fclose(f);
  }
  g_ui_stop.store(false);
  std::signal(SIGINT, on_ui_stop_signal);
  std::signal(SIGTERM, on_ui_stop_signal);
  std::thread timer;
  std::atomic<bool> done{false};
  if (a.duration_s > 0.0) {
    timer = std::thread([&] {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.duration_s);
      while (!done.load() && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      g_ui_stop.store(true);
    });
  }
  session.run(g_ui_stop);
  done.store(true);
  if (timer.joinable()) timer.join();
  server.reset();
  std::printf("phalanx ui: stopped; every finger it drove is idle\n");
  return kExitOk;
}

}  // namespace

void register_ui(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out) {
  auto a = std::make_shared<UiArgs>();
  CLI::App* cmd = app.add_subcommand("ui", "web dashboard: live plots, overview, parameters, commands (127.0.0.1)");
  add_can_options(*cmd, a->can, false);
  cmd->add_option("--port", a->port, "TCP port (0: any free one)")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd->add_option("--listen", a->listen, "address to bind; anything but 127.0.0.1 exposes the hand to the network")
      ->capture_default_str();
  cmd->add_option("--param", a->params, "NAME=VALUE, a dashboard parameter (see --help-params)");
  cmd->add_flag("--help-params", a->list_params, "print the dashboard's parameters and exit");
  cmd->add_option("--duration", a->duration_s, "seconds, then stop (default: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--url-file", a->url_file, "also write the URL (with the token) to FILE (tests)");
  out.emplace_back(cmd, [=] { return run_ui(*a); });
}

}  // namespace phalanx::cli
