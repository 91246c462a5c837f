#pragma once
// The dashboard's web server: civetweb (Debian's libcivetweb-dev, HTTP and
// WebSocket in one small C library). Serves the embedded page, the hand
// model, the overview, the candump export and commands over HTTP, and one
// WebSocket per page: telemetry batches and the overview out, commands in.
//
// Every request passes the gate (ui_security.hpp) first: a Host that is not
// this server or a foreign Origin gets 403 (a WebSocket upgrade too, with the
// reason, before any handshake: civetweb's begin_request); a body
// above request_limit gets 413 before it is read (a WebSocket message above
// it closes that connection); a POST without Content-Length gets 411.
// Commands that write need the token (HTTP: X-Phalanx-Token header or
// ?token=; WebSocket: ?token= on the upgrade): 403 without it, and nothing
// is queued. Read-only viewers need no token.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "host_tools/ui/hand_session.hpp"
#include "host_tools/ui/ui_security.hpp"

struct mg_context;
struct mg_connection;

namespace phalanx::ui {

struct ServerOptions {
  std::string listen = "127.0.0.1";
  std::uint16_t port = 0;  // 0: any free port
  unsigned threads = 16;   // civetweb workers: each open page's WebSocket holds one
};

class UiServer {
 public:
  /// Starts listening; throws std::runtime_error (address in use, ...).
  UiServer(HandSession& session, const UiParams& p, const ServerOptions& o, std::string token);
  ~UiServer();
  UiServer(const UiServer&) = delete;
  UiServer& operator=(const UiServer&) = delete;

  [[nodiscard]] std::uint16_t port() const { return gate_->port(); }
  [[nodiscard]] std::string url() const;
  /// A line for every page and the server's log.
  void broadcast_log(const std::string& level, const std::string& text);

  // civetweb's callbacks (C linkage trampolines call these).
  /// Before civetweb routes a request: a WebSocket upgrade that fails the
  /// gate gets 403 with the reason here, before any handshake (0: go on).
  int on_begin_request(mg_connection* conn);
  int on_http(mg_connection* conn);
  int on_ws_connect(const mg_connection* conn);
  void on_ws_ready(mg_connection* conn);
  int on_ws_data(mg_connection* conn, int bits, char* data, std::size_t len);
  void on_ws_close(const mg_connection* conn);

 private:
  struct Client {
    std::uint64_t id = 0;
    bool writer = false;
    bool ready = false;
    mg_connection* conn = nullptr;
  };
  void stream_loop();
  void send_to(Client& c, const std::string& text);
  int reply(mg_connection* conn, int status, const std::string& type, const std::string& body);
  std::string gate_error(const mg_connection* conn) const;

  HandSession& session_;
  UiParams p_;
  ServerOptions o_;
  std::unique_ptr<RequestGate> gate_;
  mg_context* ctx_ = nullptr;
  std::mutex clients_mutex_;
  std::map<const mg_connection*, Client> clients_;
  std::atomic<std::uint64_t> next_id_{1};
  std::atomic<bool> stop_{false};
  std::atomic<int> inflight_{0};  // command answers still on their way
  std::thread streamer_;
};

}  // namespace phalanx::ui
