// The dashboard's web server (see ui_server.hpp).
#include "host_tools/ui/ui_server.hpp"

#include <civetweb.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <future>
#include <stdexcept>
#include <vector>

#include "host_tools/ui/ui_assets.hpp"
#include "host_tools/ui/ui_messages.hpp"

namespace phalanx::ui {

namespace {

constexpr int kHttpOk = 200;
constexpr int kHttpBadRequest = 400;
constexpr int kHttpForbidden = 403;
constexpr int kHttpNotFound = 404;
constexpr int kHttpMethodNotAllowed = 405;
constexpr int kHttpLengthRequired = 411;
constexpr int kHttpTooLarge = 413;
constexpr int kHttpUnavailable = 503;
constexpr std::size_t kReadChunk = 4096;
constexpr int kWsOpcodeMask = 0x0F;
constexpr double kMsPerS = 1e3;

UiServer* self_of(const mg_connection* conn) { return static_cast<UiServer*>(mg_get_user_data(mg_get_context(conn))); }

extern "C" int ui_begin_request(mg_connection* conn) { return self_of(conn)->on_begin_request(conn); }
extern "C" int ui_http_handler(mg_connection* conn, void* /*cbdata*/) { return self_of(conn)->on_http(conn); }
extern "C" int ui_ws_connect(const mg_connection* conn, void* /*cbdata*/) { return self_of(conn)->on_ws_connect(conn); }
extern "C" void ui_ws_ready(mg_connection* conn, void* /*cbdata*/) { self_of(conn)->on_ws_ready(conn); }
extern "C" int ui_ws_data(mg_connection* conn, int bits, char* data, size_t len, void* /*cbdata*/) {
  return self_of(conn)->on_ws_data(conn, bits, data, len);
}
extern "C" void ui_ws_close(const mg_connection* conn, void* /*cbdata*/) { self_of(conn)->on_ws_close(conn); }
extern "C" int ui_log_message(const mg_connection* /*conn*/, const char* message) {
  std::fprintf(stderr, "phalanx ui: civetweb: %s\n", message);
  return 1;
}

std::string header(const mg_connection* conn, const char* name) {
  const char* v = mg_get_header(conn, name);
  return v != nullptr ? std::string(v) : std::string();
}

/// Whether an Upgrade header asks for a WebSocket ("websocket", any case,
/// possibly among other protocols).
bool names_websocket(const std::string& upgrade) {
  std::string lower(upgrade);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower.find("websocket") != std::string::npos;
}

std::string query(const mg_connection* conn) {
  const char* q = mg_get_request_info(conn)->query_string;
  return q != nullptr ? std::string(q) : std::string();
}

}  // namespace

UiServer::UiServer(HandSession& session, const UiParams& p, const ServerOptions& o, std::string token)
    : session_(session), p_(p), o_(o) {
  mg_init_library(0);
  mg_callbacks cb{};
  cb.log_message = ui_log_message;
  cb.begin_request = ui_begin_request;
  const std::string listen =
      (o.listen.find(':') != std::string::npos ? "[" + o.listen + "]" : o.listen) + ":" + std::to_string(o.port);
  const std::string threads = std::to_string(o.threads);
  const char* options[] = {"listening_ports", listen.c_str(), "num_threads", threads.c_str(), "request_timeout_ms",
                           "10000", "websocket_timeout_ms", "3600000", "enable_keep_alive", "yes",
                           // civetweb's defaults ("*") answer a CORS preflight
                           // (OPTIONS) itself, before the gate, with
                           // Access-Control-Allow-Origin: *; empty: no CORS
                           // headers, and OPTIONS reaches on_http's gate.
                           "access_control_allow_origin", "", "access_control_allow_methods", "",
                           "access_control_allow_headers", "", nullptr};
  ctx_ = mg_start(&cb, this, options);
  if (ctx_ == nullptr) {
    mg_exit_library();
    throw std::runtime_error("cannot listen on " + listen + " (address in use or not this machine's?)");
  }
  mg_server_port ports[4]{};
  const int n = mg_get_server_ports(ctx_, 4, ports);
  if (n < 1) {
    mg_stop(ctx_);
    mg_exit_library();
    throw std::runtime_error("no listening port after start on " + listen);
  }
  gate_ = std::make_unique<RequestGate>(o.listen, static_cast<std::uint16_t>(ports[0].port), std::move(token));
  mg_set_request_handler(ctx_, "/", ui_http_handler, nullptr);
  mg_set_websocket_handler(ctx_, "/ws", ui_ws_connect, ui_ws_ready, ui_ws_data, ui_ws_close, nullptr);
  streamer_ = std::thread([this] { stream_loop(); });
}

UiServer::~UiServer() {
  stop_.store(true);
  if (streamer_.joinable()) streamer_.join();
  while (inflight_.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  mg_stop(ctx_);
  mg_exit_library();
}

std::string UiServer::url() const {
  const std::string host = o_.listen == "0.0.0.0" || o_.listen == "::" ? "127.0.0.1" : gate_->hosts().back();
  const std::string shown = o_.listen == "127.0.0.1" || host == "127.0.0.1" ? "127.0.0.1" : host;
  return "http://" + shown + ":" + std::to_string(port()) + "/?token=" + gate_->token();
}

std::string UiServer::gate_error(const mg_connection* conn) const {
  if (std::string e = gate_->check_host(header(conn, "Host")); !e.empty()) return e;
  return gate_->check_origin(header(conn, "Origin"));
}

int UiServer::reply(mg_connection* conn, int status, const std::string& type, const std::string& body) {
  const char* text = status == kHttpOk ? "OK" : (status == kHttpForbidden ? "Forbidden" : "Error");
  std::string ws;  // the page's WebSocket under every name this server answers to
  for (const std::string& h : gate_->hosts()) {
    if (h.front() != '[') ws += " ws://" + h + ":" + std::to_string(port());  // chromium takes no IPv6 literal here
  }
  mg_printf(conn,
            "HTTP/1.1 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\nCache-Control: no-store\r\n"
            "X-Frame-Options: DENY\r\nX-Content-Type-Options: nosniff\r\nReferrer-Policy: no-referrer\r\n"
            "Content-Security-Policy: default-src 'self'; connect-src 'self'%s; "
            "style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:\r\n\r\n",
            status, text, type.c_str(), body.size(), ws.c_str());
  mg_write(conn, body.data(), body.size());
  return status;
}

int UiServer::on_begin_request(mg_connection* conn) {
  // Only WebSocket upgrades are gated here: civetweb would otherwise call the
  // connect handler, whose refusal closes the socket without an answer. A
  // browser (and a test) then sees a dead connection, not a refusal. Plain
  // HTTP passes on to on_http, which has the same gate.
  const mg_request_info* ri = mg_get_request_info(conn);
  const std::string path = ri->local_uri != nullptr ? ri->local_uri : "";
  if (path != "/ws" && !names_websocket(header(conn, "Upgrade"))) return 0;  // civetweb goes on
  const std::string e = gate_error(conn);
  if (e.empty()) return 0;
  std::fprintf(stderr, "phalanx ui: refused a WebSocket upgrade of %s (403 before the handshake): %s\n", path.c_str(),
               e.c_str());
  return reply(conn, kHttpForbidden, "application/json",
               nlohmann::json{{"ok", false}, {"error", "WebSocket refused: " + e}}.dump());
}

int UiServer::on_http(mg_connection* conn) {
  const mg_request_info* ri = mg_get_request_info(conn);
  const std::string method = ri->request_method != nullptr ? ri->request_method : "";
  const std::string path = ri->local_uri != nullptr ? ri->local_uri : "/";
  const auto json_error = [](const std::string& e) { return nlohmann::json{{"ok", false}, {"error", e}}.dump(); };
  if (const std::string e = gate_error(conn); !e.empty()) {
    std::fprintf(stderr, "phalanx ui: refused %s %s: %s\n", method.c_str(), path.c_str(), e.c_str());
    return reply(conn, kHttpForbidden, "application/json", json_error(e));
  }
  const auto limit = static_cast<long long>(p_.request_limit);
  if (ri->content_length > limit) {
    std::fprintf(stderr, "phalanx ui: refused %s %s: body of %lld bytes (limit %lld)\n", method.c_str(), path.c_str(),
                 ri->content_length, limit);
    return reply(conn, kHttpTooLarge, "application/json",
                 json_error("request body of " + std::to_string(ri->content_length) + " bytes; the limit is " +
                            std::to_string(limit)));
  }
  if (method == "GET") {
    const std::string p = path == "/" ? "/index.html" : path;
    if (const Asset* a = find_asset(p)) return reply(conn, kHttpOk, std::string(a->type), std::string(a->body));
    const std::string q = query(conn);
    if (p == "/api/hand") {
      nlohmann::json j = session_.hand_model();
      j["writer"] = gate_->authorised(query_value(q, "token")) || gate_->authorised(header(conn, "X-Phalanx-Token"));
      return reply(conn, kHttpOk, "application/json", j.dump());
    }
    if (p == "/api/overview") return reply(conn, kHttpOk, "application/json", session_.overview());
    if (p == "/api/identify") return reply(conn, kHttpOk, "application/json", session_.identify_result().dump());
    if (p == "/api/candump") {
      double from = 0.0;
      double to = 0.0;
      try {
        from = std::stod(query_value(q, "from"));
        to = std::stod(query_value(q, "to"));
      } catch (const std::exception&) {
        return reply(conn, kHttpBadRequest, "application/json",
                     json_error("candump: from and to (wall-clock ms) are required numbers"));
      }
      return reply(conn, kHttpOk, "text/plain; charset=utf-8", session_.candump(from, to));
    }
    return reply(conn, kHttpNotFound, "application/json", json_error("no such page: " + p));
  }
  if (method != "POST" || path != "/api/command") {
    return reply(conn, kHttpMethodNotAllowed, "application/json", json_error(method + " " + path + " is not served"));
  }
  if (ri->content_length < 0) {
    return reply(conn, kHttpLengthRequired, "application/json", json_error("Content-Length is required"));
  }
  std::string body(static_cast<std::size_t>(ri->content_length), '\0');
  std::size_t got = 0;
  while (got < body.size()) {
    const int r = mg_read(conn, body.data() + got, std::min(kReadChunk, body.size() - got));
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  body.resize(got);
  const ParsedCommand pc = parse_command(body, session_, 0);
  if (!pc.command) {
    std::fprintf(stderr, "phalanx ui: refused command: %s\n", pc.error.c_str());
    return reply(conn, kHttpBadRequest, "application/json", json_error(pc.error));
  }
  const bool authorised =
      gate_->authorised(header(conn, "X-Phalanx-Token")) || gate_->authorised(query_value(query(conn), "token"));
  if (pc.write && !authorised) {
    std::fprintf(stderr, "phalanx ui: refused a write without the token (nothing done)\n");
    return reply(conn, kHttpForbidden, "application/json",
                 json_error("this command writes: it needs the token of this run (read-only without it)"));
  }
  std::future<CommandResult> f = session_.submit(*pc.command);
  if (f.wait_for(std::chrono::duration<double>(static_cast<double>(p_.command_timeout))) != std::future_status::ready) {
    return reply(conn, kHttpUnavailable, "application/json", json_error("no answer from the bus loop in time"));
  }
  const CommandResult r = f.get();
  return reply(conn, kHttpOk, "application/json",
               nlohmann::json{{"ok", r.ok}, {"error", r.error}, {"data", r.data}}.dump());
}

int UiServer::on_ws_connect(const mg_connection* conn) {
  // The second line: on_begin_request has answered a refused upgrade with
  // 403 already, so this only fires if that gate were bypassed.
  if (const std::string e = gate_error(conn); !e.empty()) {
    std::fprintf(stderr, "phalanx ui: refused a WebSocket in the connect handler: %s\n", e.c_str());
    return 1;  // civetweb closes the connection without an answer
  }
  Client c;
  c.id = next_id_.fetch_add(1);
  c.writer = gate_->authorised(query_value(query(conn), "token"));
  const std::lock_guard lock(clients_mutex_);
  clients_[conn] = c;
  return 0;
}

void UiServer::on_ws_ready(mg_connection* conn) {
  nlohmann::json hello = session_.hand_model();
  hello["t"] = "hello";
  std::uint64_t id = 0;
  {
    const std::lock_guard lock(clients_mutex_);
    Client& c = clients_[conn];
    c.conn = conn;
    c.ready = true;
    hello["writer"] = c.writer;
    id = c.id;
  }
  hello["client"] = id;
  const std::string text = hello.dump();
  const std::string ov = session_.overview();
  mg_lock_connection(conn);
  mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size());
  mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, ov.data(), ov.size());
  mg_unlock_connection(conn);
}

int UiServer::on_ws_data(mg_connection* conn, int bits, char* data, std::size_t len) {
  const int opcode = bits & kWsOpcodeMask;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG) return 1;
  Client c;
  {
    const std::lock_guard lock(clients_mutex_);
    const auto it = clients_.find(conn);
    if (it == clients_.end()) return 0;
    c = it->second;
  }
  const auto reply_ws = [conn](const std::string& text) {
    mg_lock_connection(conn);
    mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size());
    mg_unlock_connection(conn);
  };
  if (len > static_cast<std::size_t>(p_.request_limit)) {
    std::fprintf(stderr, "phalanx ui: closed a WebSocket: message of %zu bytes (limit %.0f)\n", len,
                 static_cast<double>(p_.request_limit));
    return 0;
  }
  if (opcode != MG_WEBSOCKET_OPCODE_TEXT) {
    reply_ws(result_message(CommandResult{false, "malformed message: text frames (JSON) only", {}}, nullptr));
    return 1;
  }
  const std::string_view text(data, len);
  nlohmann::json id = nullptr;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.is_object() && j.contains("id")) id = j["id"];
  } catch (const std::exception&) {
  }
  const ParsedCommand pc = parse_command(text, session_, c.id);
  if (!pc.command) {
    std::fprintf(stderr, "phalanx ui: refused a message: %s\n", pc.error.c_str());
    reply_ws(result_message(CommandResult{false, pc.error, {}}, id));
    return 1;
  }
  if (pc.write && !c.writer) {
    reply_ws(result_message(CommandResult{false, "read-only: this page has no token (nothing done)", {}}, id));
    return 1;
  }
  // Answered from another thread so that civetweb's worker is free for the
  // connection's next frames (a long parameter write).
  auto future = std::make_shared<std::future<CommandResult>>(session_.submit(*pc.command));
  ++inflight_;
  std::thread([this, conn, future, id, cid = c.id] {
    struct Done {
      std::atomic<int>& n;
      ~Done() { --n; }
    } done{inflight_};
    const bool ready = future->wait_for(std::chrono::duration<double>(static_cast<double>(p_.command_timeout))) ==
                       std::future_status::ready;
    const CommandResult r = ready ? future->get() : CommandResult{false, "no answer from the bus loop in time", {}};
    const std::string answer = result_message(r, id);
    const std::lock_guard lock(clients_mutex_);
    const auto it = clients_.find(conn);
    if (it == clients_.end() || it->second.id != cid) return;  // the page went away meanwhile
    send_to(it->second, answer);
  }).detach();
  return 1;
}

void UiServer::on_ws_close(const mg_connection* conn) {
  std::uint64_t id = 0;
  {
    const std::lock_guard lock(clients_mutex_);
    const auto it = clients_.find(conn);
    if (it == clients_.end()) return;
    id = it->second.id;
    clients_.erase(it);
  }
  session_.owner_gone(id);
}

void UiServer::send_to(Client& c, const std::string& text) {
  if (!c.ready || c.conn == nullptr) return;
  mg_lock_connection(c.conn);
  mg_websocket_write(c.conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size());
  mg_unlock_connection(c.conn);
}

void UiServer::broadcast_log(const std::string& level, const std::string& text) {
  std::fprintf(stderr, "phalanx ui: %s: %s\n", level.c_str(), text.c_str());
  const std::string msg = nlohmann::json{{"t", "log"}, {"level", level}, {"text", text}}.dump();
  const std::lock_guard lock(clients_mutex_);
  for (auto& [conn, c] : clients_) send_to(c, msg);
}

void UiServer::stream_loop() {
  using clock = std::chrono::steady_clock;
  auto next = clock::now();
  auto next_overview = next;
  const auto period =
      std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(static_cast<double>(p_.stream_period)));
  const auto ov_period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(static_cast<double>(p_.overview_period)));
  while (!stop_.load()) {
    next += period;
    std::this_thread::sleep_until(next);
    const std::vector<Sample> samples = session_.take_samples();
    std::string ov;
    if (clock::now() >= next_overview) {
      ov = session_.overview();
      next_overview += ov_period;
    }
    if (samples.empty() && ov.empty()) continue;
    const std::string tel = samples.empty() ? std::string() : telemetry_message(samples);
    const std::lock_guard lock(clients_mutex_);
    for (auto& [conn, c] : clients_) {
      if (!tel.empty()) send_to(c, tel);
      if (!ov.empty()) send_to(c, ov);
    }
  }
  (void)kMsPerS;
}

}  // namespace phalanx::ui
